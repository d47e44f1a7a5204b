"""Reader for LIGGGHTS text dumps (custom and local); layout in :mod:`cavefrag.liggghts.dumps`."""

from __future__ import annotations

import io
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import BinaryIO

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.liggghts.dump_frame import DumpFrame, FrameError, StrPath, frame_label

# ---------------------------------------------------------------------------------------------- text

# LIGGGHTS prints NaN as "nan" or "-nan"; pandas must not treat anything else (e.g. empty fields) as NaN
_NAN_TOKENS = ["nan", "-nan", "NaN", "-NaN"]
_ITEM = b"ITEM:"
_HEADER_LINES = 9  # TIMESTEP, step, NUMBER OF ..., n, BOX BOUNDS, 3 box lines, ATOMS/ENTRIES
READ_CHUNK_BYTES = 1 << 20
"""Bytes :func:`iter_text_dump` reads from the file at a time (more while a frame does not fit)."""


@dataclass(frozen=True, eq=False)
class _TextHeader:
    """Header of one text frame and where its numeric block lies in the file (byte offsets)."""

    step: int
    n_rows: int
    box_m: NDArray[np.float64]
    tilt: NDArray[np.float64] | None
    columns: tuple[str, ...]
    start: int
    stop: int


def _next_line(buf: bytes, pos: int) -> tuple[str, int]:
    """The header line starting at ``pos`` (stripped) and the offset after it."""
    if pos >= len(buf):
        raise FrameError("file ends inside the frame header")
    end = buf.find(b"\n", pos)
    if end < 0:
        raise FrameError("file ends inside the frame header (line without newline)")
    return buf[pos:end].decode("ascii", errors="replace").strip(), end + 1


def _expect_item(line: str, *items: str) -> str:
    """Check that ``line`` is ``ITEM: <one of items>...``; return the matching item name."""
    for item in items:
        if line.startswith(f"ITEM: {item}"):
            return item
    expected = " or ".join(f"'ITEM: {item}'" for item in items)
    raise FrameError(f"expected {expected}, found {line[:80]!r}")


def _parse_int(line: str, what: str) -> int:
    try:
        return int(line)
    except ValueError:
        raise FrameError(f"bad {what} {line[:80]!r}") from None


def _parse_box(lines: list[str], triclinic: bool) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Box bounds ``(3, 2)`` and tilt factors (triclinic only) from the 3 lines after ITEM: BOX BOUNDS."""
    width = 3 if triclinic else 2
    fields = [line.split() for line in lines]
    if any(len(f) != width for f in fields):
        raise FrameError(f"box bounds need 3 lines of {width} numbers, got {lines}")
    try:
        values = np.array([[float(v) for v in f] for f in fields])
    except ValueError:
        raise FrameError(f"bad box bounds {lines}") from None
    return values[:, :2], (values[:, 2] if triclinic else None)


def _text_step_at(buf: bytes, pos: int) -> int | None:
    """The step of the text frame starting at ``pos``, None if unreadable (for error messages)."""
    try:
        line, pos = _next_line(buf, pos)
        _expect_item(line, "TIMESTEP")
        return _parse_int(_next_line(buf, pos)[0], "time step")
    except FrameError:
        return None


def _parse_text_header(buf: bytes, pos: int) -> tuple[_TextHeader, int]:
    """Parse the frame header at ``pos``; return it (block not yet delimited) and the block start."""
    line, pos = _next_line(buf, pos)
    _expect_item(line, "TIMESTEP")
    line, pos = _next_line(buf, pos)
    step = _parse_int(line, "time step")
    line, pos = _next_line(buf, pos)
    kind = _expect_item(line, "NUMBER OF ATOMS", "NUMBER OF ENTRIES")
    line, pos = _next_line(buf, pos)
    n_rows = _parse_int(line, "row count")
    if n_rows < 0:
        raise FrameError(f"negative row count {n_rows}")
    line, pos = _next_line(buf, pos)
    _expect_item(line, "BOX BOUNDS")
    triclinic = "xy xz yz" in line
    box_lines = []
    for _ in range(3):
        box_line, pos = _next_line(buf, pos)
        box_lines.append(box_line)
    box, tilt = _parse_box(box_lines, triclinic)
    line, pos = _next_line(buf, pos)
    _expect_item(line, "ATOMS" if kind == "NUMBER OF ATOMS" else "ENTRIES")
    columns = tuple(line.split()[2:])
    if not columns:
        raise FrameError(f"no column names in {line!r}")
    return _TextHeader(step, n_rows, box, tilt, columns, pos, pos), pos


def _check_block(buf: bytes, header: _TextHeader) -> None:
    """Check that the numeric block has one newline-terminated line per row (no data parsing)."""
    start, stop = header.start, header.stop
    if stop > start and buf[stop - 1 : stop] != b"\n":
        raise FrameError("last row is not terminated by a newline (file truncated?)")
    n_lines = buf.count(b"\n", start, stop)
    if n_lines != header.n_rows:
        raise FrameError(f"header says {header.n_rows} rows, found {n_lines} lines")


def _scan_text(buf: bytes, path: Path) -> list[_TextHeader]:
    """Locate and check the headers and numeric blocks of all frames (a loop over frames, not rows)."""
    headers: list[_TextHeader] = []
    pos = 0
    while pos < len(buf):
        try:
            header, start = _parse_text_header(buf, pos)
            stop = buf.find(_ITEM, start)
            header = replace(header, stop=len(buf) if stop < 0 else stop)
            _check_block(buf, header)
        except FrameError as exc:
            raise ValueError(f"{frame_label(path, len(headers), _text_step_at(buf, pos))}: {exc}") from None
        headers.append(header)
        pos = header.stop
    return headers


def _table_to_array(table: pd.DataFrame, n_columns: int) -> NDArray[np.float64]:
    """The first ``n_columns`` columns of ``table`` as an ``(n_rows, n_columns)`` float64 array.

    Filled column by column (contiguous copies); the result is Fortran-ordered, so columns are contiguous.
    """
    out = np.empty((n_columns, len(table)))
    for i in range(n_columns):
        out[i] = table[i].to_numpy(dtype=np.float64)
    return out.T


def _parse_single_spaced(block: bytes, n_columns: int) -> NDArray[np.float64]:
    """Fast path: rows of values separated by single spaces, optionally ending in a space (as LIGGGHTS).

    Only the optional trailing field may be empty; an empty field elsewhere (short row, double space,
    leading space), a row with an extra value or a non-numeric field raises ValueError.
    """
    na_values = {i: _NAN_TOKENS for i in range(n_columns)} | {n_columns: [""]}
    table = pd.read_csv(
        io.BytesIO(block),
        sep=" ",
        header=None,
        names=list(range(n_columns + 1)),
        dtype=np.float64,
        engine="c",
        keep_default_na=False,
        na_values=na_values,
    )
    if not table[n_columns].isna().all():
        raise ValueError(f"a row has more than {n_columns} fields")
    return _table_to_array(table, n_columns)


def _parse_whitespace(block: bytes, n_columns: int) -> NDArray[np.float64]:
    """General path: rows of ``n_columns`` values separated by any whitespace (e.g. padded formats)."""
    table = pd.read_csv(
        io.BytesIO(block),
        sep=r"\s+",
        header=None,
        names=list(range(n_columns)),
        dtype=np.float64,
        engine="c",
        keep_default_na=False,
        na_values=_NAN_TOKENS,
    )
    return _table_to_array(table, n_columns)


def _parse_numbers(block: bytes, n_columns: int) -> NDArray[np.float64]:
    """Parse rows of ``n_columns`` numbers with the pandas C parser (single-space fast path first).

    Raises ValueError on a row with too many or too few fields and on non-numeric fields; blank lines
    are skipped (the caller compares the row count with the header).
    """
    if not block or block.isspace():
        return np.empty((0, n_columns))
    try:
        return _parse_single_spaced(block, n_columns)
    except ValueError:  # includes pandas' ParserError
        return _parse_whitespace(block, n_columns)


def _fields_per_line(block: bytes) -> NDArray[np.int64]:
    """Number of whitespace-separated fields on each newline-terminated line of ``block`` (vectorised)."""
    chars = np.frombuffer(block, dtype=np.uint8)
    space = np.isin(chars, np.frombuffer(b" \t\r\n\v\f", dtype=np.uint8))
    newline = chars == ord("\n")
    field_start = ~space & np.concatenate(([True], space[:-1]))
    line_of_char = np.cumsum(newline) - newline
    return np.bincount(line_of_char[field_start], minlength=int(newline.sum()))


def _row_problem(block: bytes, n_columns: int, first_line: int) -> str:
    """Describe the first row of ``block`` whose field count is not ``n_columns`` ('' if none).

    ``first_line`` is the (1-based) line number of the block's first row in the file.
    """
    counts = _fields_per_line(block)
    bad = np.flatnonzero(counts != n_columns)
    if bad.size == 0:
        return ""
    row = int(bad[0])
    return f"row {row} (line {first_line + row} of the file) has {counts[row]} fields, expected {n_columns}"


def _parse_frame(buf: bytes, header: _TextHeader, lines_before: int = 0) -> NDArray[np.float64]:
    """Parse one frame's numeric block, as a FrameError on any problem.

    ``lines_before``: lines of the file before ``buf`` (for the line numbers in error messages)."""
    block = buf[header.start : header.stop]
    try:
        data = _parse_numbers(block, len(header.columns))
    except ValueError as exc:
        first_line = lines_before + buf.count(b"\n", 0, header.start) + 1
        problem = _row_problem(block, len(header.columns), first_line)
        raise FrameError(
            problem or f"bad data rows from line {first_line} of the file: {str(exc).strip()}"
        ) from None
    if data.shape[0] != header.n_rows:
        raise FrameError(f"header says {header.n_rows} rows, parsed {data.shape[0]}")
    return data


def _parse_group(buf: bytes, path: Path, headers: list[_TextHeader], first: int) -> list[NDArray[np.float64]]:
    """Data of consecutive frames with the same columns, parsed by one pandas call.

    On failure the frames are parsed one by one to name the bad frame in the error.
    """
    counts = [h.n_rows for h in headers]
    try:
        joined = b"".join(memoryview(buf)[h.start : h.stop] for h in headers)
        data = _parse_numbers(joined, len(headers[0].columns))
        if data.shape[0] != sum(counts):
            raise ValueError("row count mismatch")
        return np.split(data, np.cumsum(counts)[:-1])
    except ValueError:  # includes pandas' ParserError
        pass
    arrays = []
    for offset, header in enumerate(headers):
        try:
            arrays.append(_parse_frame(buf, header))
        except FrameError as exc:
            raise ValueError(f"{frame_label(path, first + offset, header.step)}: {exc}") from None
    raise ValueError(f"{path}: frames {first}..{first + len(headers) - 1}: data rows could not be parsed")


def _runs_of_columns(headers: list[_TextHeader]) -> list[tuple[int, int]]:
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
        while (stop := self.buf.find(_ITEM, search)) < 0:
            search = max(start, len(self.buf) - len(_ITEM) + 1)
            if not self.more():
                return -1
        return stop

    def drop(self, n_bytes: int, n_lines: int) -> None:
        """Forget the first ``n_bytes`` bytes (a checked frame of ``n_lines`` lines)."""
        self.buf = self.buf[n_bytes:]
        self.lines_before += n_lines


def _window_frame(window: _TextWindow, path: Path, index: int) -> tuple[DumpFrame, _TextHeader]:
    """Read, check and parse the frame at the start of ``window`` (its bytes stay in the window)."""
    while not window.has_lines(_HEADER_LINES) and window.more():
        pass
    buf = window.buf
    try:
        header, start = _parse_text_header(buf, 0)
        stop = window.find_item(start)
        buf = window.buf
        header = replace(header, stop=len(buf) if stop < 0 else stop)
        _check_block(buf, header)
    except FrameError as exc:
        raise ValueError(f"{frame_label(path, index, _text_step_at(window.buf, 0))}: {exc}") from None
    try:
        data = _parse_frame(buf, header, window.lines_before)
    except FrameError as exc:
        raise ValueError(f"{frame_label(path, index, header.step)}: {exc}") from None
    return DumpFrame(header.step, header.box_m, header.columns, data, header.tilt), header


def _text_frames(path: Path, chunk_bytes: int) -> Iterator[DumpFrame]:
    with path.open("rb") as handle:
        window = _TextWindow(handle, chunk_bytes)
        index = 0
        while window.buf or window.more():
            frame, header = _window_frame(window, path, index)
            window.drop(header.stop, _HEADER_LINES + header.n_rows)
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


# -------------------------------------------------------------------------------------------- binary
