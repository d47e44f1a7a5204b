"""Schedule CSVs for the tests (one place): rows (drawpoint, start month, end month, tonnes) to a file."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from cavefrag.cave.schedule_csv import SCHEDULE_COLUMNS


def write_schedule(
    path: Path, rows: Iterable[tuple[object, ...]], header: Iterable[str] = SCHEDULE_COLUMNS
) -> Path:
    """A schedule CSV at ``path``: values written as given (``repr`` of floats, strings as they are)."""
    lines = [",".join(header)] + [",".join(v if isinstance(v, str) else repr(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path
