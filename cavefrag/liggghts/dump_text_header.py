"""The header of a LIGGGHTS text dump frame (TIMESTEP, row count, box, column names) and the check
that its numeric block has one line per row; layout in :mod:`cavefrag.liggghts.dumps`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cavefrag.liggghts.dump_frame import FrameError

ITEM = b"ITEM:"
"""The start of every header line of a text dump (and the end of a frame's numeric block)."""
HEADER_LINES = 9
"""Header lines of a frame: TIMESTEP, step, NUMBER OF ..., n, BOX BOUNDS, 3 box lines, ATOMS/ENTRIES."""


@dataclass(frozen=True, eq=False)
class TextHeader:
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


def text_step_at(buf: bytes, pos: int) -> int | None:
    """The step of the text frame starting at ``pos``, None if unreadable (for error messages)."""
    try:
        line, pos = _next_line(buf, pos)
        _expect_item(line, "TIMESTEP")
        return _parse_int(_next_line(buf, pos)[0], "time step")
    except FrameError:
        return None


def parse_text_header(buf: bytes, pos: int) -> tuple[TextHeader, int]:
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
    return TextHeader(step, n_rows, box, tilt, columns, pos, pos), pos


def check_block(buf: bytes, header: TextHeader) -> None:
    """Check that the numeric block has one newline-terminated line per row (no data parsing)."""
    start, stop = header.start, header.stop
    if stop > start and buf[stop - 1 : stop] != b"\n":
        raise FrameError("last row is not terminated by a newline (file truncated?)")
    n_lines = buf.count(b"\n", start, stop)
    if n_lines != header.n_rows:
        raise FrameError(f"header says {header.n_rows} rows, found {n_lines} lines")
