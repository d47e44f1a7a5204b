"""A schedule file (``cave.draw.schedule_csv``, docs/schedule.md §1): its rows, checked on their own
(names, numbers, periods that do not overlap) with one-line errors naming key, file, row and value,
and the reporting windows they give. The plans the DEM draws by: :mod:`cavefrag.cave.schedule`.
"""

from __future__ import annotations

import csv
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cavefrag.core.errors import key_value

SCHEDULE_KEY = "cave.draw.schedule_csv"
SCHEDULE_COLUMNS = ("drawpoint", "period_start_month", "period_end_month", "tonnes")
"""Columns of a schedule CSV (other columns of a planning system's export are ignored)."""
KG_PER_T = 1000.0
_NAME = re.compile(r"DP(\d+)")


def drawpoint_name(k: int) -> str:
    """The name of the sector's drawpoint ``k`` (0-based, row-major k = j·drawpoints_x + i,
    :mod:`cavefrag.cave.geometry`): ``DP01`` for k = 0, two digits at least."""
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
        raise ValueError(f"a drawpoint index is an integer ≥ 0, got {k!r}")
    return f"DP{int(k) + 1:02d}"


@dataclass(frozen=True)
class ScheduleRow:
    """One row of a schedule CSV: ``row`` is its row number as a spreadsheet shows it (header = 1)."""

    drawpoint: int
    start_month: float
    end_month: float
    tonnes: float
    row: int


class ScheduleError(ValueError):
    """A schedule refused: the message names the config key, the file, the row and the value."""

    def __init__(self, path: str | Path, row: int | None, problem: str) -> None:
        where = f": row {row}" if row is not None else ""
        super().__init__(f"{key_value(SCHEDULE_KEY, str(path))}{where}: {problem}")


def read_schedule_csv(path: str | Path) -> tuple[ScheduleRow, ...]:
    """The rows of a schedule CSV, checked on their own (names, numbers, periods that do not overlap);
    :func:`plans_from_rows` checks them against the sector. :class:`ScheduleError` on the first problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's export may start with a BOM
    except FileNotFoundError:
        raise ScheduleError(
            path, None, f"no such file (relative to the working directory {Path.cwd()})"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScheduleError(path, None, f"not a readable UTF-8 text file ({exc})") from None
    reader = csv.DictReader(text.splitlines())
    header = [name.strip() for name in reader.fieldnames or []]
    missing = [c for c in SCHEDULE_COLUMNS if c not in header]
    if missing:
        raise ScheduleError(
            path, 1, f"the header has no column {', '.join(missing)} (it has: {', '.join(header)})"
        )
    rows = []
    for raw in reader:  # the reader skips blank lines; line_num is the row's line in the file
        cells = {k.strip(): (v or "").strip() for k, v in raw.items() if k is not None}
        if any(cells.values()):  # not a row of empty cells (",,,")
            rows.append(_parse_row(path, reader.line_num, cells))
    if not rows:
        raise ScheduleError(path, None, "no rows below the header")
    _check_overlaps(path, rows)
    return tuple(rows)


def _parse_row(path: Path, number: int, cells: dict[str, str]) -> ScheduleRow:
    name = cells["drawpoint"]
    match = _NAME.fullmatch(name)
    if match is None or int(match.group(1)) < 1:
        raise ScheduleError(
            path, number, f"drawpoint = {name!r}: not a drawpoint name (DP01, DP02, … in the sector's order)"
        )
    values = {}
    for column in SCHEDULE_COLUMNS[1:]:
        try:
            value = float(cells[column])
        except ValueError:
            raise ScheduleError(path, number, f"{column} = {cells[column]!r}: not a number") from None
        if not math.isfinite(value):
            raise ScheduleError(path, number, f"{column} = {cells[column]!r}: not a finite number")
        if value < 0.0:
            raise ScheduleError(path, number, f"{column} = {cells[column]!r}: negative")
        values[column] = value
    start, end = values["period_start_month"], values["period_end_month"]
    if end <= start:
        raise ScheduleError(
            path,
            number,
            f"period_end_month = {cells['period_end_month']!r}: not after period_start_month = {start:g}",
        )
    return ScheduleRow(int(match.group(1)) - 1, start, end, values["tonnes"], number)


def _check_overlaps(path: Path, rows: Sequence[ScheduleRow]) -> None:
    by_drawpoint: dict[int, list[ScheduleRow]] = {}
    for row in rows:
        by_drawpoint.setdefault(row.drawpoint, []).append(row)
    for k, own in by_drawpoint.items():
        own = sorted(own, key=lambda r: (r.start_month, r.row))
        for before, after in itertools.pairwise(own):
            if after.start_month < before.end_month:
                raise ScheduleError(
                    path,
                    max(before.row, after.row),
                    f"{drawpoint_name(k)} months {after.start_month:g}–{after.end_month:g} overlap months "
                    f"{before.start_month:g}–{before.end_month:g} of row {min(before.row, after.row)}",
                )


def params_rows(draw: Mapping[str, Any]) -> list[ScheduleRow]:
    """The schedule's rows in a draw's params (:func:`cavefrag.cave.keys.draw_params`; none: [])."""
    return [ScheduleRow(*row) for row in draw.get("schedule", {}).get("rows", [])]


def schedule_boundaries(rows: Sequence[ScheduleRow]) -> list[float]:
    """The months that start or end a period of any drawpoint, after month 0: the default reporting
    windows (``mine.report_months``) of a schedule. A window in which no drawpoint draws (a shutdown)
    joins the next one (the last joins the one before): every window has ore to report."""
    ends = sorted({m for r in rows for m in (r.start_month, r.end_month) if m > 0.0})
    kept: list[float] = []
    for end in ends:
        if _draws_between(rows, kept[-1] if kept else 0.0, end):
            kept.append(end)
    if not kept:
        return ends  # nothing draws: refused later, naming the schedule
    kept[-1] = ends[-1]  # an idle tail joins the last window that draws
    return kept


def empty_window(rows: Sequence[ScheduleRow], report_months: Sequence[float]) -> tuple[float, float] | None:
    """The first reporting window (months) in which no drawpoint of the schedule draws, or None."""
    starts = [0.0, *report_months[:-1]]
    for start, end in zip(starts, report_months, strict=True):
        if not _draws_between(rows, start, end):
            return float(start), float(end)
    return None


def _draws_between(rows: Sequence[ScheduleRow], start: float, end: float) -> bool:
    """Whether a row with tonnes overlaps months [start, end)."""
    return any(r.tonnes > 0.0 and r.start_month < end and r.end_month > start for r in rows)
