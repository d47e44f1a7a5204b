"""A draw schedule: how much each drawpoint draws, month by month (mass drawn is the clock, docs/schedule.md).

Every drawpoint k has a plan M_k(t), its cumulative scheduled mass (kg) at DEM month t: piecewise
linear, a constant rate (kg/month) between breakpoints, zero while the drawpoint is idle. The DEM draws
drawpoint k while its own clock M_k⁻¹(mass it has drawn) is not ahead of the sector's clock
M⁻¹(mass the sector has drawn), M = Σ_k M_k; the inverse of a plan is the *last* month at which the plan
has drawn that much, so an idle period is jumped over (:meth:`DrawpointPlan.month_of`). A constant
rate is a plan of one segment, the default (``mine.draw_rate_t_per_day`` × ``cave.draw.rate_factors``).

DEM months start with the warm-up (``cave.draw.warm_up_columns``: each drawpoint at its mean scheduled
rate) and the mine's month 0 follows it. A schedule is the CSV of ``cave.draw.schedule_csv``
(:data:`SCHEDULE_COLUMNS`, one row per drawpoint and period, tonnes in t: converted to kg here).
"""

from __future__ import annotations

import csv
import itertools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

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


def schedule_boundaries(rows: Sequence[ScheduleRow]) -> list[float]:
    """The months that start or end a period of any drawpoint, after month 0: the default reporting
    windows (``mine.report_months``) of a schedule. A window in which no drawpoint draws (a shutdown)
    joins the next one (the last joins the one before): every window has ore to report."""
    ends = sorted({m for r in rows for m in (r.start_month, r.end_month) if m > 0.0})
    drawing = [r for r in rows if r.tonnes > 0.0]
    kept: list[float] = []
    for end in ends:
        start = kept[-1] if kept else 0.0
        if any(r.start_month < end and r.end_month > start for r in drawing):
            kept.append(end)
    if not kept:
        return ends  # nothing draws: refused later, naming the schedule
    kept[-1] = ends[-1]  # an idle tail joins the last window that draws
    return kept


def empty_window(rows: Sequence[ScheduleRow], report_months: Sequence[float]) -> tuple[float, float] | None:
    """The first reporting window (months) in which no drawpoint of the schedule draws, or None."""
    drawing = [r for r in rows if r.tonnes > 0.0]
    starts = [0.0, *report_months[:-1]]
    for start, end in zip(starts, report_months, strict=True):
        if not any(r.start_month < end and r.end_month > start for r in drawing):
            return float(start), float(end)
    return None


@dataclass(frozen=True)
class DrawpointPlan:
    """Cumulative scheduled mass M(t): rate ``rates_kg_per_month[j]`` from ``months[j]`` to
    ``months[j + 1]`` (DEM months, ``months[0]`` = 0), and ``tail_rate_kg_per_month`` (> 0) after the
    last breakpoint, so that a clock keeps running past the plan's end."""

    months: tuple[float, ...]
    rates_kg_per_month: tuple[float, ...]
    tail_rate_kg_per_month: float

    def __post_init__(self) -> None:
        if len(self.months) != len(self.rates_kg_per_month) + 1 or self.months[0] != 0.0:
            raise ValueError(f"a plan needs breakpoints from month 0 and one rate per segment, got {self}")
        if any(b <= a for a, b in itertools.pairwise(self.months)) or min(self.rates_kg_per_month) < 0.0:
            raise ValueError(f"a plan's months increase and its rates are ≥ 0, got {self}")
        if not self.tail_rate_kg_per_month > 0.0:
            raise ValueError(f"a plan's tail rate is > 0, got {self.tail_rate_kg_per_month!r}")

    @property
    def end_month(self) -> float:
        return self.months[-1]

    @property
    def cumulative_kg(self) -> NDArray[np.float64]:
        """M at each breakpoint (kg)."""
        steps = np.diff(np.asarray(self.months)) * np.asarray(self.rates_kg_per_month)
        return np.concatenate([[0.0], np.cumsum(steps)])

    @property
    def total_kg(self) -> float:
        return float(self.cumulative_kg[-1])

    def kg_at(self, months: ArrayLike) -> NDArray[np.float64]:
        """M(t) (kg) at DEM months ``months`` (linear at the tail rate after the plan's end)."""
        t = np.asarray(months, dtype=float)
        inside = np.interp(t, self.months, self.cumulative_kg)
        return np.where(
            t > self.end_month, self.total_kg + (t - self.end_month) * self.tail_rate_kg_per_month, inside
        )

    def segments(self) -> list[tuple[float, float, float, float]]:
        """(m0, m1, t0, rate) of every segment that draws, in order, the tail last (m1 = ∞; merged with
        the last segment when that has the tail's rate): the month of a mass m in [m0, m1) is
        t0 + (m − m0)/rate (the deck evaluates the same)."""
        m = self.cumulative_kg
        out = [
            (float(m[j]), float(m[j + 1]), self.months[j], rate)
            for j, rate in enumerate(self.rates_kg_per_month)
            if rate > 0.0
        ]
        if out and self.rates_kg_per_month[-1] == self.tail_rate_kg_per_month:  # one line into the tail
            return [*out[:-1], (out[-1][0], math.inf, out[-1][2], out[-1][3])]
        return [*out, (float(m[-1]), math.inf, self.end_month, self.tail_rate_kg_per_month)]

    def month_of(self, kg: ArrayLike) -> NDArray[np.float64]:
        """The last DEM month at which the plan has drawn at most ``kg``: M⁻¹, jumping idle periods."""
        mass = np.asarray(kg, dtype=float)
        out = np.full(mass.shape, np.nan)
        for m0, m1, t0, rate in self.segments():
            inside = (mass >= m0) & (mass < m1)
            out = np.where(inside, t0 + (mass - m0) / rate, out)
        return out


@dataclass(frozen=True)
class DrawSchedule:
    """The plans of every drawpoint of a sector and the warm-up they start with (DEM months)."""

    plans: tuple[DrawpointPlan, ...]
    warm_up_months: float
    source: str  # "constant rates" or the schedule file

    @classmethod
    def constant(
        cls, rates_kg_per_month: Sequence[float], months: float, warm_up_months: float
    ) -> DrawSchedule:
        """Each drawpoint at its own constant rate for ``months`` DEM months (today's default)."""
        plans = tuple(DrawpointPlan((0.0, float(months)), (float(r),), float(r)) for r in rates_kg_per_month)
        return cls(plans, float(warm_up_months), "constant rates")

    @property
    def n_drawpoints(self) -> int:
        return len(self.plans)

    @property
    def end_month(self) -> float:
        return max(p.end_month for p in self.plans)

    @property
    def mean_rates_kg_per_month(self) -> tuple[float, ...]:
        """Each drawpoint's scheduled mass over the schedule's months (kg/month)."""
        return tuple(p.total_kg / self.end_month for p in self.plans)

    def sector(self) -> DrawpointPlan:
        """The sector's plan M = Σ_k M_k (rates summed over the union of the breakpoints)."""
        months = sorted({t for p in self.plans for t in p.months})
        rates = [sum(_rate_at(p, a) for p in self.plans) for a in months[:-1]]
        tail = sum(p.tail_rate_kg_per_month for p in self.plans)
        return DrawpointPlan(tuple(months), tuple(rates), tail)

    def kg_at(self, months: float) -> float:
        """Mass (kg) the whole sector has drawn by DEM month ``months``."""
        return float(sum(p.kg_at(months) for p in self.plans))


def _rate_at(plan: DrawpointPlan, month: float) -> float:
    """The plan's rate on the segment that starts at or contains ``month`` (the tail after its end)."""
    if month >= plan.end_month:
        return plan.tail_rate_kg_per_month
    return plan.rates_kg_per_month[int(np.searchsorted(plan.months, month, side="right")) - 1]


def plans_from_rows(
    rows: Sequence[ScheduleRow], n_drawpoints: int, warm_up_kg: float, source: str
) -> DrawSchedule:
    """The DEM's plans of a schedule: a warm-up drawing ``warm_up_kg`` in all at every drawpoint's
    mean scheduled rate, then the schedule's periods (idle between them). :class:`ScheduleError` for a
    drawpoint the sector does not have or a schedule that draws nothing."""
    for row in rows:
        if row.drawpoint >= n_drawpoints:
            raise ScheduleError(
                source,
                row.row,
                f"drawpoint = {drawpoint_name(row.drawpoint)!r}: the sector has {n_drawpoints} drawpoint(s) "
                f"({drawpoint_name(0)}–{drawpoint_name(n_drawpoints - 1)}, x fastest as in its layout chart)",
            )
    end = max(r.end_month for r in rows)
    totals = [sum(r.tonnes * KG_PER_T for r in rows if r.drawpoint == k) for k in range(n_drawpoints)]
    if sum(totals) <= 0.0:
        raise ScheduleError(source, None, "every row has 0 tonnes: the schedule draws nothing")
    mean = [t / end for t in totals]
    warm_up = warm_up_kg / sum(mean)
    fallback = sum(totals) / end / n_drawpoints  # tail of a drawpoint with no tonnes: any rate > 0
    plans = []
    for k in range(n_drawpoints):
        segments, cursor = [(0.0, warm_up, mean[k])], warm_up
        for row in sorted((r for r in rows if r.drawpoint == k), key=lambda r: r.start_month):
            a, b = warm_up + row.start_month, warm_up + row.end_month
            segments += [(cursor, a, 0.0), (a, b, row.tonnes * KG_PER_T / (row.end_month - row.start_month))]
            cursor = b
        segments.append((cursor, warm_up + end, 0.0))
        months, rates = _merged(segments)
        positive = [r for r in rates if r > 0.0]
        plans.append(DrawpointPlan(months, rates, positive[-1] if positive else fallback))
    return DrawSchedule(tuple(plans), warm_up, str(source))


def _merged(segments: Sequence[tuple[float, float, float]]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Breakpoints and rates of contiguous (start, end, rate) segments from month 0: empty segments
    dropped, neighbours of equal rate merged (a constant-rate schedule is one segment)."""
    months, rates = [0.0], []
    for a, b, rate in segments:
        if b <= a:
            continue
        if rates and rates[-1] == rate:
            months[-1] = b
        else:
            months.append(b)
            rates.append(rate)
    return tuple(months), tuple(rates)


def first_row_beyond(
    rows: Sequence[ScheduleRow], schedule: DrawSchedule, capacity_kg: float
) -> ScheduleRow | None:
    """The first row, by its period's end, by whose end the sector has drawn more than ``capacity_kg``
    (warm-up included), or None."""
    for row in sorted(rows, key=lambda r: (r.end_month, r.row)):
        if schedule.kg_at(schedule.warm_up_months + row.end_month) > capacity_kg:
            return row
    return None
