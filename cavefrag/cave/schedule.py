"""A draw schedule: how much each drawpoint draws, month by month (mass drawn is the clock, docs/schedule.md).

Every drawpoint k has a plan M_k(t), its cumulative scheduled mass (kg) at DEM month t: piecewise
linear, a constant rate (kg/month) between breakpoints, zero while the drawpoint is idle. The DEM draws
drawpoint k while its own clock M_k⁻¹(mass it has drawn) is not ahead of the sector's clock
M⁻¹(mass the sector has drawn), M = Σ_k M_k; the inverse of a plan is the *last* month at which the plan
has drawn that much, so an idle period is jumped over (:meth:`DrawpointPlan.month_of`). A constant
rate is a plan of one segment, the default (``mine.draw_rate_t_per_day`` × ``cave.draw.rate_factors``).

DEM months start with the warm-up (``cave.draw.warm_up_columns``: each drawpoint at its mean scheduled
rate) and the mine's month 0 follows it. A schedule is the CSV of ``cave.draw.schedule_csv``
(:mod:`cavefrag.cave.schedule_csv`, one row per drawpoint and period, tonnes in t: converted to kg here).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.cave.schedule_csv import KG_PER_T, ScheduleError, ScheduleRow, drawpoint_name, empty_window

DAYS_PER_MONTH = 365.25 / 12.0
"""A month of draw is a twelfth of a Julian year (30.44 days)."""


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


def draw_schedule(
    n_drawpoints: int,
    column_kg: float,
    mine: Mapping[str, Any],
    draw: Mapping[str, Any],
    rows: list[ScheduleRow],
) -> DrawSchedule:
    """The sector's plans: the rows of ``cave.draw.schedule_csv`` when given, else every drawpoint at
    ``mine.draw_rate_t_per_day`` × its ``cave.draw.rate_factors``; both after a warm-up of
    ``cave.draw.warm_up_columns`` column masses (``column_kg``: the sector's footprint × column height
    at the bulk density) at the mean rates."""
    warm_up_kg = float(draw["warm_up_columns"]) * column_kg
    source = draw.get("schedule_csv")
    if source:
        if draw["rate_factors"] is not None:
            raise ScheduleError(
                source, None, "cave.draw.rate_factors is given too: a schedule sets every rate"
            )
        schedule = plans_from_rows(rows, n_drawpoints, warm_up_kg, source)
        empty = empty_window(rows, mine["report_months"])
        if empty is not None:
            raise ScheduleError(
                source,
                None,
                f"no drawpoint draws in the reporting window of months {empty[0]:g}–{empty[1]:g} "
                f"(mine.report_months): a window needs ore; join it to the next one",
            )
        last = float(max(mine["report_months"]))
        if last > schedule.end_month - schedule.warm_up_months:
            raise ScheduleError(
                source,
                None,
                f"its last period ends at month {schedule.end_month - schedule.warm_up_months:g}, before "
                f"mine.report_months' last window ends (month {last:g})",
            )
        return schedule
    factors = draw["rate_factors"] or [1.0] * n_drawpoints
    if len(factors) != n_drawpoints:
        raise ValueError(
            f"config key 'cave.draw.rate_factors' = {list(factors)!r}: {len(factors)} values but the "
            f"sector has {n_drawpoints} drawpoints"
        )
    rate = mine["draw_rate_t_per_day"] * 1000.0 * DAYS_PER_MONTH
    warm_up = warm_up_kg / (rate * sum(factors))
    return DrawSchedule.constant(
        [float(rate * f) for f in factors], warm_up + float(max(mine["report_months"])), warm_up
    )


def first_row_beyond(
    rows: Sequence[ScheduleRow], schedule: DrawSchedule, capacity_kg: float
) -> ScheduleRow | None:
    """The first row, by its period's end, by whose end the sector has drawn more than ``capacity_kg``
    (warm-up included), or None."""
    for row in sorted(rows, key=lambda r: (r.end_month, r.row)):
        if schedule.kg_at(schedule.warm_up_months + row.end_month) > capacity_kg:
            return row
    return None
