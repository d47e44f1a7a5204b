"""The draw schedule's plans: M_k(t) and its inverse, the warm-up, and the per-element accounting."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cavefrag.cave.draw_log import element_months
from cavefrag.cave.schedule import DrawpointPlan, DrawSchedule, plans_from_rows
from cavefrag.cave.schedule_csv import (
    KG_PER_T,
    ScheduleRow,
    drawpoint_name,
    empty_window,
    schedule_boundaries,
)

ROWS = (
    ScheduleRow(0, 0.0, 6.0, 60.0, 2),
    ScheduleRow(0, 12.0, 18.0, 30.0, 3),  # idle from month 6 to 12
    ScheduleRow(1, 3.0, 18.0, 90.0, 4),  # idle until month 3
)


def test_drawpoint_names_follow_the_sector_order():
    assert [drawpoint_name(k) for k in (0, 8, 99)] == ["DP01", "DP09", "DP100"]
    with pytest.raises(ValueError, match="integer ≥ 0"):
        drawpoint_name(-1)


def test_a_constant_rate_is_one_open_segment_and_its_clock_is_mass_over_rate_to_the_last_bit():
    """The default draw (constant rates) keeps today's clock m / r exactly, so its DEM is unchanged."""
    rates = [9131250.0, 2 * 9131250.0 / 3.0]
    schedule = DrawSchedule.constant(rates, 13.1, 1.1)
    mass = np.random.default_rng(1).uniform(0.0, 3.0e8, 1000)
    for plan, rate in zip(schedule.plans, rates, strict=True):
        assert plan.segments() == [(0.0, np.inf, 0.0, rate)]
        assert np.array_equal(plan.month_of(mass), mass / rate)
    assert np.array_equal(schedule.sector().month_of(mass), mass / sum(rates))


def test_the_plan_draws_each_period_its_tonnes_and_nothing_while_idle():
    schedule = plans_from_rows(ROWS, 2, warm_up_kg=0.0, source="s.csv")
    dp1, dp2 = schedule.plans
    np.testing.assert_allclose(dp1.kg_at([0, 3, 6, 9, 12, 15, 18]), [0, 30e3, 60e3, 60e3, 60e3, 75e3, 90e3])
    np.testing.assert_allclose(dp2.kg_at([0, 3, 18]), [0.0, 0.0, 90e3])
    assert schedule.sector().total_kg == pytest.approx(180e3, rel=1e-15)
    assert schedule_boundaries(ROWS) == [3.0, 6.0, 12.0, 18.0]


def test_a_shutdown_joins_the_next_reporting_window():
    """No drawpoint draws in months 6–8 (and DP02's 0 t row does not count): 0–6, 6–12, then 12–20
    (the idle tail joins the last window)."""
    rows = [
        ScheduleRow(0, 0.0, 6.0, 60.0, 2),
        ScheduleRow(1, 6.0, 8.0, 0.0, 3),
        ScheduleRow(0, 8.0, 12.0, 30.0, 4),
        ScheduleRow(1, 12.0, 18.0, 30.0, 5),
        ScheduleRow(1, 18.0, 20.0, 0.0, 6),
    ]
    assert schedule_boundaries(rows) == [6.0, 12.0, 20.0]
    assert empty_window(rows, [6.0, 12.0, 20.0]) is None
    assert empty_window(rows, [6.0, 8.0, 12.0]) == (6.0, 8.0)


def test_the_clock_is_the_last_month_with_that_mass_so_an_idle_period_is_jumped():
    dp1 = plans_from_rows(ROWS, 2, 0.0, "s.csv").plans[0]
    months = dp1.month_of([0.0, 30e3, 60e3 - 1.0, 60e3, 75e3, 90e3, 100e3])
    np.testing.assert_allclose(months, [0.0, 3.0, 6.0 - 1e-4, 12.0, 15.0, 18.0, 20.0])
    idle_start = plans_from_rows(ROWS, 2, 0.0, "s.csv").plans[1]
    assert idle_start.month_of(0.0) == 3.0  # a drawpoint that starts late waits for its period


def test_month_of_inverts_kg_at_on_random_schedules():
    """M(M⁻¹(m)) = m for every mass, and M⁻¹(M(t)) ≥ t (= t where the plan draws)."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        months = np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 6.0, 8))])
        rates = rng.uniform(0.0, 1e7, 8) * (rng.random(8) > 0.3)
        plan = DrawpointPlan(tuple(months), tuple(rates), 1e6)
        mass = rng.uniform(0.0, plan.total_kg * 1.1, 500)
        np.testing.assert_allclose(plan.kg_at(plan.month_of(mass)), mass, rtol=1e-12, atol=1e-6)
        t = rng.uniform(0.0, months[-1], 500)
        back = plan.month_of(plan.kg_at(t))
        assert np.all(back >= t - 1e-9)
        drawing = rates[np.searchsorted(months, t, side="right") - 1] > 0.0
        np.testing.assert_allclose(back[drawing], t[drawing], rtol=1e-9)


def test_the_warm_up_draws_its_mass_at_the_mean_rates_before_month_0():
    schedule = plans_from_rows(ROWS, 2, warm_up_kg=45e3, source="s.csv")
    mean_total = 180e3 / 18.0
    assert schedule.warm_up_months == pytest.approx(45e3 / mean_total, rel=1e-15)
    w = schedule.warm_up_months
    np.testing.assert_allclose([p.kg_at(w) for p in schedule.plans], [22.5e3, 22.5e3])  # 90 t of 18 each
    dp1 = schedule.plans[0]
    np.testing.assert_allclose(dp1.kg_at(w + 6.0) - dp1.kg_at(w), 60.0 * KG_PER_T)


def test_a_constant_schedule_file_gives_the_constant_rate_plan():
    """Two equal periods at the config's rate merge with the warm-up into one segment: the same deck."""
    rate = 300.0 * 1000.0 * 365.25 / 12.0
    rows = [
        ScheduleRow(0, 0.0, 6.0, rate * 6 / KG_PER_T, 2),
        ScheduleRow(0, 6.0, 12.0, rate * 6 / KG_PER_T, 3),
    ]
    column_kg = 1.234e7
    from_file = plans_from_rows(rows, 1, column_kg, "c.csv")
    constant = DrawSchedule.constant([rate], column_kg / rate + 12.0, column_kg / rate)
    assert from_file.plans[0].segments() == constant.plans[0].segments()
    assert from_file.warm_up_months == constant.warm_up_months


def test_each_element_gets_its_drawpoint_clock_at_its_middle_and_periods_hold_their_tonnes():
    """Drawn in whole batches, accounted element by element: every period within one element."""
    schedule = plans_from_rows(ROWS, 2, 0.0, "s.csv")
    rng = np.random.default_rng(3)
    parts = []
    for k, plan in enumerate(schedule.plans):
        masses = rng.uniform(500.0, 2500.0, int(plan.total_kg / 1000.0) + 40)
        batch = np.repeat(np.arange(len(masses) // 8 + 1), 8)[: len(masses)]
        parts.append(pd.DataFrame({"drawpoint": k, "step": batch * 10 + k, "mass_kg": masses}))
    table = pd.concat(parts).sort_values(["step", "drawpoint"], kind="stable").reset_index(drop=True)
    table["month"] = element_months(table, schedule)
    for row in ROWS:
        mine = table[
            (table["drawpoint"] == row.drawpoint)
            & table["month"].between(row.start_month, row.end_month, "left")
        ]
        assert abs(mine["mass_kg"].sum() - row.tonnes * KG_PER_T) <= table["mass_kg"].max()
    dp1 = table[table["drawpoint"] == 0]
    assert not dp1["month"].between(6.0, 12.0, "neither").any()  # nothing drawn while idle
