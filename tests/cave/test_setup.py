"""Cave setup from config: air gap against months, drawpoint rates, the DEM opening and timestep."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cavefrag.cave.draw_log import DrawLog
from cavefrag.cave.elements import drawn_loading
from cavefrag.cave.geometry import drawbell_floor, gates, horizontal_projected_area_m2, normals
from cavefrag.cave.history_file import WORK_FIELDS
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.schedule import DAYS_PER_MONTH
from cavefrag.cave.setup import MIN_OPENING_DIAMETERS, CaveSetup, air_gap_at
from cavefrag.config import load_config

REPO = Path(__file__).resolve().parents[2]


def test_air_gap_is_constant_or_linear_in_the_table_and_constant_beyond():
    np.testing.assert_array_equal(air_gap_at([0.0, 5.0], 20.0, None), [20.0, 20.0])
    table = {"months": [0.0, 12.0], "height_m": [40.0, 60.0]}
    np.testing.assert_allclose(air_gap_at([0.0, 3.0, 12.0, 30.0], 20.0, table), [40.0, 45.0, 60.0, 60.0])


def test_default_sector_rates_opening_and_timestep():
    cfg = load_config(REPO / "config" / "config.yaml")
    cfg["cave"]["sector"].update(drawpoints_x=2, drawpoints_y=2)
    cfg["cave"]["draw"]["rate_factors"] = [1.0, 2.0, 1.0, 0.5]
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    rate = cfg["mine"]["draw_rate_t_per_day"] * 1000.0 * DAYS_PER_MONTH
    rates = [plan.rates_kg_per_month for plan in setup.schedule.plans]
    assert rates == [(rate,), (2 * rate,), (rate,), (0.5 * rate,)]  # one segment each, for the whole draw
    assert setup.mine_opening_m == 4.5
    assert setup.geometry.opening_m == pytest.approx(MIN_OPENING_DIAMETERS * 2 * setup.radius_large_m)
    assert setup.timestep_s == pytest.approx(0.05 * setup.time_limits_s()["linear contact time"])
    assert settle_params(cfg)["cave"]["dem"]["ranks"] == cfg["cave"]["dem"]["ranks"]  # keyed by ranks


def test_drawbell_floor_and_gates_cover_the_footprint_with_upward_normals():
    cfg = load_config(REPO / "config" / "config.yaml")
    setup = CaveSetup.from_config(settle_params(cfg))
    g = setup.geometry
    floor, closed = drawbell_floor(g, setup.radius_large_m), gates(g)
    total = horizontal_projected_area_m2(floor) + horizontal_projected_area_m2(closed)
    assert total == pytest.approx(g.footprint_m2, rel=1e-12)
    assert np.all(normals(floor)[:, 2] > 0.0) and np.all(normals(closed)[:, 2] == 1.0)
    with pytest.raises(ValueError, match="leaves no drawbell slope"):
        drawbell_floor(g, 0.5 * (g.spacing_x_m - g.opening_m))


def test_energy_frames_must_divide_the_event():
    """The energy budget closes at every extraction event, so a frame must fall on each."""
    cfg = load_config(REPO / "config" / "config.yaml")
    assert CaveSetup.from_config(settle_params(cfg), draw_params(cfg)).energy_every_steps == 100
    cfg["cave"]["draw"]["energy_every_steps"] = 300  # event_steps 800
    with pytest.raises(ValueError, match=r"'cave\.draw\.energy_every_steps' = 300 must divide"):
        CaveSetup.from_config(settle_params(cfg), draw_params(cfg))


def test_the_warm_up_draws_one_column_mass_before_month_0():
    cfg = load_config(REPO / "config" / "config.yaml")
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    g, mine = setup.geometry, cfg["mine"]
    column_kg = (
        g.footprint_m2 * g.column_height_m * mine["rock_density_kg_m3"] * (1.0 - mine["bulk_porosity"])
    )
    total_rate = sum(plan.rates_kg_per_month[0] for plan in setup.schedule.plans)
    assert setup.warm_up_months == pytest.approx(column_kg / total_rate, rel=1e-12)
    assert setup.draw_months == pytest.approx(setup.warm_up_months + max(mine["report_months"]), rel=1e-12)
    cfg["cave"]["draw"]["warm_up_columns"] = 0.0
    bare = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    assert bare.warm_up_months == 0.0 and bare.draw_months == max(mine["report_months"])


def test_drawn_elements_get_the_mines_months_and_a_complete_history_flag():
    """Month 0 is the end of the warm-up; an element that entered after the draw began is complete."""
    log = DrawLog(
        pd.DataFrame({"id": [1, 2, 3], "drawpoint": 0, "step": [10, 20, 30], "mass_kg": 1.0, "radius_m": 1.0,
                      "x_m": 0.0, "y_m": 0.0, "z_m": 0.0, "month": [2.0, 12.0, 15.0]}),
    )  # fmt: skip
    table = {"id": np.array([3, 2, 1]), "entry_month": np.array([11.0, 0.5, 0.0])}
    table |= {k: np.zeros(3) for k in ("gamma", "stress_gamma_pa", "max_mean_stress_pa")}
    table |= {k: np.zeros(3) for k in ("max_interval_mean_stress_pa", *WORK_FIELDS)}
    table |= {k: np.zeros(3) for k in ("months_plug", "months_shearing", "months_stagnant")}
    drawn = drawn_loading(log, table, 20.0, None, warm_up_months=10.0)
    np.testing.assert_allclose(drawn["month"], [-8.0, 2.0, 5.0])
    np.testing.assert_allclose(drawn["entry_month"], [-10.0, -9.5, 1.0])
    assert drawn["complete_history"].tolist() == [False, True, True]
