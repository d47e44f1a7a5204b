"""Reader for LIGGGHTS text dumps (custom and local), whole or lazily; layout in
:mod:`cavefrag.liggghts.dumps`, the frame header in :mod:`cavefrag.liggghts.dump_text_header`, the
numeric blocks in :mod:`cavefrag.liggghts.dump_text_block`."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from cavefrag.liggghts.dump_frame import DumpFrame, FrameError, StrPath, frame_label
from cavefrag.liggghts.dump_text_block import parse_frame, parse_numbers
from cavefrag.liggghts.dump_text_header import (
    HEADER_LINES,
    ITEM,
    TextHeader,
    check_block,
    parse_text_header,
    text_step_at,
)

READ_CHUNK_BYTES = 1 << 20
"""Bytes :func:`iter_text_dump` reads from the file at a time (more while a frame does not fit)."""


def _scan_text(buf: bytes, path: Path) -> list[TextHeader]:
    """Locate and check the headers and numeric blocks of all frames (a loop over frames, not rows)."""
    headers: list[TextHeader] = []
    pos = 0
    while pos < len(buf):
        try:
            header, start = parse_text_header(buf, pos)
            stop = buf.find(ITEM, start)
            header = replace(header, stop=len(buf) if stop < 0 else stop)
            check_block(buf, header)
        except FrameError as exc:
            raise ValueError(f"{frame_label(path, len(headers), text_step_at(buf, pos))}: {exc}") from None
        headers.append(header)
        pos = header.stop
    return headers


def _parse_group(buf: bytes, path: Path, headers: list[TextHeader], first: int) -> list[NDArray[np.float64]]:
    """Data of consecutive frames with the same columns, parsed by one pandas call.

    On failure the frames are parsed one by one to name the bad frame in the error.
    """
    counts = [h.n_rows for h in headers]
    try:
        joined = b"".join(memoryview(buf)[h.start : h.stop] for h in headers)
        data = parse_numbers(joined, len(headers[0].columns))
        if data.shape[0] != sum(counts):
            raise ValueError("row count mismatch")
        return np.split(data, np.cumsum(counts)[:-1])
    except ValueError:  # includes pandas' ParserError
        pass
    arrays = []
    for offset, header in enumerate(headers):
        try:
            arrays.append(parse_frame(buf, header))
        except FrameError as exc:
            raise ValueError(f"{frame_label(path, first + offset, header.step)}: {exc}") from None
    raise ValueError(f"{path}: frames {first}..{first + len(headers) - 1}: data rows could not be parsed")


def _runs_of_columns(headers: list[TextHeader]) -> list[tuple[int, int]]:
    """``(first, stop)`` index ranges of consecutive frames sharing the same columns."""
    runs: list[tuple[int, int]] = []
    first = 0
    for i in range(1, len(headers) + 1):
        if i == len(headers) or headers[i].columns != headers[first].columns:
            runs.append((first, i))
            first = i
    return runs


def read_text_dump(path: StrPath) -> list[DumpFrame]:
    """All frames of a LIGGGHTS/LAMMPS text dump (``dump custom`` or ``dump local``), in file order.

    Row counts may change from frame to frame; zero-row frames are valid; an empty file has no frames.
    Rows keep the file order (unsorted unless the dump used ``dump_modify sort``). A truncated or
    malformed file (missing or bad header lines, fewer or more rows than the header says, a row with a
    wrong number of fields or a non-numeric field) raises ValueError naming the file, frame and step.
    Vectorised: the numeric blocks of consecutive frames with equal columns go through one call of the
    pandas C parser. The whole file and all its frames are in memory: :func:`iter_text_dump` gives the
    same frames one at a time.
    """
    path = Path(path)
    buf = path.read_bytes()
    headers = _scan_text(buf, path)
    frames = []
    for first, stop in _runs_of_columns(headers):
        arrays = _parse_group(buf, path, headers[first:stop], first)
        for header, data in zip(headers[first:stop], arrays, strict=True):
            frames.append(DumpFrame(header.step, header.box_m, header.columns, data, header.tilt))
    return frames


class _TextWindow:
    """The bytes of a text dump from the start of the current frame on, read from the file as needed."""

    def __init__(self, handle: BinaryIO, chunk_bytes: int) -> None:
        self.handle, self.chunk_bytes = handle, chunk_bytes
        self.buf = b""
        self.lines_before = 0  # lines of the file before buf
        self.eof = False

    def more(self) -> bool:
        """Append the next bytes of the file (at least as many as are held: amortised linear for a
        large frame); False at the end of the file."""
        if self.eof:
            return False
        data = self.handle.read(max(self.chunk_bytes, len(self.buf)))
        if not data:
            self.eof = True
            return False
        self.buf += data
        return True

    def has_lines(self, n_lines: int) -> bool:
        """Whether ``buf`` holds ``n_lines`` complete lines."""
        pos = 0
        for _ in range(n_lines):
            pos = self.buf.find(b"\n", pos) + 1
            if pos == 0:
                return False
        return True

    def find_item(self, start: int) -> int:
        """Offset of the first ``ITEM:`` at or after ``start`` (reading on as needed), -1 if none."""
        search = start
        while (stop := self.buf.find(ITEM, search)) < 0:
            search = max(start, len(self.buf) - len(ITEM) + 1)
            if not self.more():
                return -1
        return stop

    def drop(self, n_bytes: int, n_lines: int) -> None:
        """Forget the first ``n_bytes`` bytes (a checked frame of ``n_lines`` lines)."""
        self.buf = self.buf[n_bytes:]
        self.lines_before += n_lines


def _window_frame(window: _TextWindow, path: Path, index: int) -> tuple[DumpFrame, TextHeader]:
    """Read, check and parse the frame at the start of ``window`` (its bytes stay in the window)."""
    while not window.has_lines(HEADER_LINES) and window.more():
        pass
    buf = window.buf
    try:
        header, start = parse_text_header(buf, 0)
        stop = window.find_item(start)
        buf = window.buf
        header = replace(header, stop=len(buf) if stop < 0 else stop)
        check_block(buf, header)
    except FrameError as exc:
        raise ValueError(f"{frame_label(path, index, text_step_at(window.buf, 0))}: {exc}") from None
    try:
        data = parse_frame(buf, header, window.lines_before)
    except FrameError as exc:
        raise ValueError(f"{frame_label(path, index, header.step)}: {exc}") from None
    return DumpFrame(header.step, header.box_m, header.columns, data, header.tilt), header


def _text_frames(path: Path, chunk_bytes: int) -> Iterator[DumpFrame]:
    with path.open("rb") as handle:
        window = _TextWindow(handle, chunk_bytes)
        index = 0
        while window.buf or window.more():
            frame, header = _window_frame(window, path, index)
            window.drop(header.stop, HEADER_LINES + header.n_rows)
            yield frame
            index += 1


def iter_text_dump(path: StrPath, chunk_bytes: int = READ_CHUNK_BYTES) -> Iterator[DumpFrame]:
    """The frames of a LIGGGHTS/LAMMPS text dump (``dump custom`` or ``dump local``), lazily, in file order.

    The file is read ``chunk_bytes`` at a time as the iterator advances, and each frame's block is
    parsed on its own (pandas C parser), so about one frame of text and its array are in memory. The
    frames are those of :func:`read_text_dump`, value for value, with the same checks and messages; an
    error in a frame is raised when the iterator reaches it, after the frames before it have been
    returned (:func:`read_text_dump` checks every header before parsing any block, so in a file with
    several faults the two may name different ones). A missing file raises at the call.
    """
    path = Path(path)
    path.stat()  # a missing file fails here, not at the first frame
    if chunk_bytes < 1:
        raise ValueError(f"chunk_bytes must be positive, got {chunk_bytes}")
    return _text_frames(path, chunk_bytes)
