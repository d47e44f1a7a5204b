"""A tiny real cave draw in LIGGGHTS (one drawpoint, 40 m of caved column, one month): the scene,
the draw log, the element histories and the hybrid chain on top of them."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cavefrag.cave.draw_log import DrawLog, read_draw_log, write_draw_log
from cavefrag.cave.elements import build_histories, frame_sample, inertial_numbers, measured_solid_fraction
from cavefrag.cave.history_file import iter_samples
from cavefrag.cave.kinematics import deformation_gradients, shear_strain_increment
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.schedule import DrawSchedule
from cavefrag.cave.stress import element_stress_pa
from cavefrag.cave.zones import ZoneThresholds
from cavefrag.comminution import psd
from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from cavefrag.hybrid.backanalysis import fit_xi, synthetic_measured
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial, cave_products, specific_energies
from cavefrag.hybrid.windows import element_loading
from tests.cave.tiny_sector import setup_of, tiny_config

UNIT_RATE = DrawSchedule.constant([1.0], 1.0, 0.0)  # 1 kg/month: months = kg

pytestmark = pytest.mark.liggghts


@pytest.fixture(scope="module")
def draw(tmp_path_factory: pytest.TempPathFactory) -> dict:
    cfg = tiny_config()
    setup = setup_of(cfg)
    root = tmp_path_factory.mktemp("cave")
    settle_dir = root / "settle"
    settle_dir.mkdir()
    settle = run_settle(setup, settle_dir, root / "settle.log")
    draw_dir = root / "draw"
    draw_dir.mkdir()
    summary = run_draw(setup, settle_dir, draw_dir, root / "draw.log")
    zones = cfg["cave"]["zones"]
    thresholds = ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"])
    log, table, steps = build_histories(
        setup, draw_dir, root / "histories.h5", thresholds, 12, "test", zones["strain_interval_months"]
    )
    write_draw_log(root / "draw_log.csv", log)
    return {
        "cfg": cfg, "setup": setup, "settle": settle, "summary": summary, "log": log, "table": table,
        "steps": steps, "root": root, "draw_dir": draw_dir, "thresholds": thresholds,
    }  # fmt: skip


def test_every_drawn_element_appears_once_in_the_log_and_in_the_histories(draw: dict) -> None:
    ids = draw["log"].table["id"].to_numpy()
    assert len(ids) > 100
    assert len(np.unique(ids)) == len(ids)
    sampled = set(draw["table"]["id"].tolist())
    assert set(ids.tolist()) <= sampled


def test_no_element_is_lost_between_samples(draw: dict) -> None:
    """An element missing from a sample must be in the draw log (drawn before that sample)."""
    log = draw["log"].table
    previous = None
    for step, (_, sample) in zip(draw["steps"], iter_samples(draw["root"] / "histories.h5"), strict=True):
        ids = set(sample["id"].tolist())
        if previous is not None:
            gone = previous[1] - ids
            drawn_between = set(log.loc[(log.step >= previous[0]) & (log.step < step), "id"].tolist())
            assert gone == drawn_between
        previous = (step, ids)
    deck = (draw["draw_dir"] / "draw.in").read_text()
    assert re.search(r"^thermo_modify lost error", deck, re.M)


def test_mass_drawn_is_the_sum_of_the_drawn_elements_and_of_the_windows(draw: dict) -> None:
    total = draw["log"].total_kg
    assert draw["summary"]["drawn_kg_liggghts"] == pytest.approx(total, rel=1e-9)
    grid = psd.grid_from_config(draw["cfg"]["size_classes"])
    primary = psd.primary_from_config(draw["cfg"]["primary_psd"], grid)
    sector = DrawnSector.from_files(
        draw["root"] / "histories.h5", draw["root"] / "draw_log.csv", grid, primary,
        draw["cfg"]["mine"], draw["cfg"]["cave"],
    )  # fmt: skip
    prediction = sector.predict(CaveMaterial.from_config(draw["cfg"]))
    reported = total - sector.warm_up["drawn_kg"] - sector.overshoot["drawn_kg"]
    assert prediction.window_mass_kg.sum() == pytest.approx(reported, rel=1e-12)
    assert np.all(prediction.window_mass_kg > 0.0)
    assert 0.0 < sector.overshoot["drawn_kg"] <= draw["log"].table.groupby("step")["mass_kg"].sum().max()
    # mass is the clock: the draw stopped at the last report month of the drawpoint's own clock
    table, rate = draw["log"].table, draw["setup"].schedule.plans[0].rates_kg_per_month[0]
    assert draw["summary"]["slowest_month"] >= 1.0
    in_plan = table["mass_kg"][table["month"] < 1.0].sum()  # the schedule's month within one element
    assert abs(in_plan - rate * 1.0) <= table["mass_kg"].max()


@pytest.fixture(scope="module")
def isolated(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """Isolated draw: one drawpoint in a 30 m × 30 m walled sector, so its corners stay stagnant."""
    cfg = tiny_config("walls")
    cfg["cave"]["sector"].update(spacing_x_m=30.0, spacing_y_m=30.0)
    cfg["mine"]["report_months"] = [1.0]
    cfg["cave"]["dem"]["settle_s"] = 30.0
    setup = setup_of(cfg)
    root = tmp_path_factory.mktemp("isolated")
    settle = run_settle(setup, root, root / "settle.log")
    summary = run_draw(setup, root, root, root / "draw.log")
    zones = cfg["cave"]["zones"]
    thresholds = ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"])
    log, table, _ = build_histories(
        setup, root, root / "histories.h5", thresholds, 12, "test", zones["strain_interval_months"]
    )
    return {"setup": setup, "settle": settle, "log": log, "table": table, "summary": summary}


def test_elements_drawn_from_above_the_drawpoint_sheared_more_than_stagnant_corners(isolated: dict) -> None:
    table, setup = isolated["table"], isolated["setup"]
    drawn = np.isin(table["id"], isolated["log"].table["id"])
    last, g = table["last_position_m"], setup.geometry
    r = np.hypot(last[:, 0] - 0.5 * g.length_x_m, last[:, 1] - 0.5 * g.length_y_m)
    corner = (~drawn) & (last[:, 2] < g.drawbell_depth_m + 6.0 * setup.element_radius_m) & (r > 15.0)
    assert corner.sum() >= 5 and drawn.sum() >= 100
    gamma_drawn, gamma_corner = np.median(table["gamma"][drawn]), np.median(table["gamma"][corner])
    # 40 m of column over a 30 m × 30 m footprint, one month drawn: the walls shear the corners too
    assert gamma_drawn > 1.5 * gamma_corner, (gamma_drawn, gamma_corner)


def energy_budget_holds(summary: dict, table: dict) -> dict:
    """The draw's budget closes within ±5 %, the per-element works add up to its channels, and no
    frictional work exceeds what the draw dissipated."""
    budget = summary["energy_budget"]
    assert budget["frames"] > 10 and budget["energy_every_steps"] == 100
    # every frame read once, whether read while the draw ran (one rank) or after it
    steps = summary["draw_end_step"] - summary["draw_start_step"]
    assert budget["frames"] == steps // budget["energy_every_steps"] + 1
    assert budget["dissipated_j"] > 0.0
    assert budget["closure"] == pytest.approx(1.0, abs=0.05), budget
    # the budget's own terms: gravity − ΔKE − Δelastic = dissipated, event by event
    balance = budget["gravity_work_j"] - budget["kinetic_energy_change_j"] - budget["elastic_energy_change_j"]
    assert balance == pytest.approx(budget["dissipated_j"], rel=1e-9)
    for channel in ("slip", "damping", "rolling"):
        assert table[f"{channel}_work_j"].sum() == pytest.approx(budget[f"{channel}_j"], rel=1e-9)
        assert budget[f"{channel}_j"] > 0.05 * budget["measured_dissipation_j"]  # every channel acts
    assert budget["pair_j"] + budget["wall_j"] == pytest.approx(budget["measured_dissipation_j"], rel=1e-9)
    assert table["slip_work_j"].sum() < budget["dissipated_j"]
    # overlaps recorded, and no centre ever reached another element's or a mesh's surface
    assert 0.0 < budget["max_pair_overlap_ratio"] < 1.0
    assert 0.0 < budget["max_wall_overlap_ratio"] < 1.0
    return budget


def test_isolated_draw_closes_its_energy_budget_with_side_walls(isolated: dict) -> None:
    budget = energy_budget_holds(isolated["summary"], isolated["table"])
    assert budget["wall_j"] > 0.05 * budget["measured_dissipation_j"]  # floor, gates and side walls


def test_walls_carry_part_of_the_weight_and_the_base_the_rest(isolated: dict) -> None:
    settle = isolated["settle"]
    assert 0.02 < settle["wall_share"] < 0.6
    corrected = settle["overburden_pa"] * (1.0 - settle["wall_share"])
    assert settle["base_stress_pa"] == pytest.approx(corrected, rel=0.2)
    assert settle["force_balance_error"] < 0.05


def test_draw_closes_its_energy_budget_and_eq6_never_exceeds_it(draw: dict, sector: tuple) -> None:
    """Eq. (6) takes ξ × the measured slip work: summed over the drawn elements at ξ = 1 it stays below
    the slip work of all elements, itself below the dissipation the budget gives."""
    budget = energy_budget_holds(draw["summary"], draw["table"])
    built, _, cfg = sector
    _, shear = specific_energies(
        element_loading(built.drawn, built.void_ratio), CaveMaterial.from_config(cfg, xi=1.0)
    )
    mass = built.drawn["mass_kg"].to_numpy(float)
    np.testing.assert_allclose(shear * mass, built.drawn["slip_work_j"], rtol=1e-9)
    assert float(np.sum(shear * mass)) <= draw["table"]["slip_work_j"].sum() <= budget["dissipated_j"]


def test_settled_base_stress_carries_the_overburden(draw: dict) -> None:
    """Periodic sector: no walls, so the floor carries the whole weight (no arching)."""
    settle = draw["settle"]
    assert settle["wall_force_n"] == 0.0
    assert settle["base_stress_pa"] == pytest.approx(settle["overburden_pa"], rel=0.2)
    assert settle["base_stress_pa"] == pytest.approx(settle["overburden_pa"], rel=0.05)
    assert settle["kinetic_energy_ratio"] < 1e-6


def test_stress_atom_in_the_column_matches_the_weight_above(draw: dict) -> None:
    """σ_zz from stress/atom ÷ (V/φ) at mid-column against the weight of the elements above per area."""
    first = next(iter(iter_samples(draw["root"] / "histories.h5")))[1]
    frame_path = sorted((draw["draw_dir"] / "frames").glob("frame_*.bin"), key=lambda p: int(p.stem[6:]))[0]
    _, sample = frame_sample(frame_path, DrawLog(pd.DataFrame({"step": [], "mass_kg": []}), UNIT_RATE))
    setup = draw["setup"]
    g = setup.geometry
    z = sample.positions_m[:, 2]
    level = g.drawbell_depth_m + 0.5 * g.column_height_m
    slab = np.abs(z - level) < 2.0 * setup.element_radius_m
    phi = measured_solid_fraction(sample, setup)
    assert 0.45 < phi < 0.65
    sigma = element_stress_pa(sample.stress_volume_pa_m3[slab], sample.radius_m[slab], phi)
    overburden = sample.mass_kg[z > level].sum() * STANDARD_GRAVITY_M_S2 / g.footprint_m2
    assert len(first["id"]) == len(sample.ids)
    assert float(sigma[:, 2].mean()) == pytest.approx(overburden, rel=0.2)


def test_draw_is_reported_with_speed_and_inertial_number(draw: dict) -> None:
    path = draw["root"] / "histories.h5"
    inertial = inertial_numbers(path, draw["steps"], draw["setup"], draw["thresholds"])
    assert inertial["n"] > 0 and math.isfinite(inertial["median"])
    fractions = {k: draw["setup"].timestep_s / v for k, v in draw["setup"].time_limits_s().items()}
    assert fractions["linear contact time"] == pytest.approx(0.05)
    assert draw["summary"]["atom_steps_per_s"] > 0


# --- the hybrid chain on the real histories -------------------------------------------------------


@pytest.fixture(scope="module")
def sector(draw: dict) -> tuple[DrawnSector, psd.SizeGrid, dict]:
    cfg = draw["cfg"]
    grid = psd.grid_from_config(cfg["size_classes"])
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    built = DrawnSector.from_files(
        draw["root"] / "histories.h5", draw["root"] / "draw_log.csv", grid, primary, cfg["mine"], cfg["cave"]
    )
    return built, grid, cfg


def test_no_air_gap_removes_the_impact_stage_exactly(sector: tuple) -> None:
    built, grid, cfg = sector
    material = CaveMaterial.from_config(cfg)
    no_gap = built.drawn.assign(fall_height_m=0.0)
    loading = element_loading(no_gap, built.void_ratio)
    products = cave_products(grid, built.primary, loading, material)
    np.testing.assert_array_equal(
        products["cave_impact"], np.broadcast_to(built.primary, products["cave_impact"].shape)
    )
    windows = dataclasses.replace(built, drawn=no_gap).predict(material)
    np.testing.assert_allclose(
        windows.sector["cave_impact"], np.broadcast_to(built.primary, (2, grid.n)), atol=1e-15
    )
    with_gap = built.predict(material)
    assert np.abs(with_gap.sector["cave_impact"] - windows.sector["cave_impact"]).max() > 1e-3


def test_full_shear_efficiency_is_finer_and_mass_is_conserved(sector: tuple) -> None:
    """ξ = 1 (all the slip work measured at the contacts goes into breakage) is finer than ξ = 0.05.
    40 m of column drawn for a month dissipates only ~0.1–0.2 kJ/kg by slip, so even ξ = 1 moves
    P50 by a few per cent (2.4 % measured on 2026-12-21); with the continuum ∫p dΓ, 5× the measured
    slip, it moved P50 by more than 10 %."""
    built, grid, cfg = sector
    low = built.predict(CaveMaterial.from_config(cfg, xi=0.05))
    high = built.predict(CaveMaterial.from_config(cfg, xi=1.0))
    for k in range(len(built.windows)):
        p50_low = psd.size_at_passing(grid, low.sector["drawpoint"][k], 0.5)
        p50_high = psd.size_at_passing(grid, high.sector["drawpoint"][k], 0.5)
        assert p50_high < 0.99 * p50_low, (p50_low, p50_high)
        for prediction in (low, high):
            for stage, psds in prediction.sector.items():
                assert abs(psds[k].sum() - 1.0) < 1e-12, stage


def test_back_analysis_recovers_the_generating_xi_of_a_synthetic_set(sector: tuple) -> None:
    built, grid, cfg = sector
    sieves = np.array([2.0, 1.5, 1.0, 0.75, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02])

    def predict(xi: float) -> np.ndarray:
        return psd.passing(built.predict(CaveMaterial.from_config(cfg, xi=xi)).sector["drawpoint"])

    # ξ is the fraction of the slip work measured at the contacts; 40 m of column drawn for a month
    # dissipates so little (~0.1–0.2 kJ/kg) that a sieving noise of 1 % hides ξ = 0.05 altogether:
    # the fit is shown a larger share and finer sieving noise
    truth_xi, noise = 0.3, 0.002
    truth = built.predict(CaveMaterial.from_config(cfg, xi=truth_xi)).sector["drawpoint"]
    measured = [
        synthetic_measured(psd.passing_at(grid, truth[k], sieves), sieves, noise, k) for k in range(2)
    ]
    fit = fit_xi(predict, measured, grid.upper_m)
    assert fit.identifiable
    assert fit.interval_low <= truth_xi <= fit.interval_high
    assert fit.interval_high / fit.interval_low < 5.0  # bounded well inside the search bounds (1e-4, 1)


def test_unequal_draw_rates_draw_mass_in_proportion(tmp_path: Path) -> None:
    """Two drawpoints, the second drawn twice as fast: mass drawn ∝ rate, both clocks reach the end."""
    cfg = tiny_config()
    cfg["cave"]["sector"].update(drawpoints_x=2)
    cfg["cave"]["draw"]["rate_factors"] = [1.0, 2.0]
    cfg["mine"]["report_months"] = [0.5]
    setup = setup_of(cfg)
    run_settle(setup, tmp_path, tmp_path / "settle.log")
    summary = run_draw(setup, tmp_path, tmp_path, tmp_path / "draw.log")
    log = read_draw_log(tmp_path / "drawn", setup.schedule)
    rates = np.array([plan.rates_kg_per_month[0] for plan in setup.schedule.plans])
    mass = log.table.groupby("drawpoint")["mass_kg"].sum()
    batch = log.table.groupby(["drawpoint", "step"])["mass_kg"].sum().max()
    months = mass / rates
    assert summary["slowest_month"] >= 0.5
    assert np.all(months >= 0.5) and np.all(months <= 0.5 + batch / rates.min())
    assert mass[1] / mass[0] == pytest.approx(2.0, rel=0.1)
    in_plan = log.table[log.table["month"] < 0.5].groupby("drawpoint")["mass_kg"].sum()
    np.testing.assert_allclose(in_plan, 0.5 * rates, atol=log.table["mass_kg"].max())  # within one element


def test_strain_of_a_homogeneous_deformation_of_the_real_packing_is_recovered(draw: dict) -> None:
    """The settled packing of the DEM sheared affinely in x–z (periodic in x, y): F and Γ exact."""
    frame = sorted((draw["draw_dir"] / "frames").glob("frame_*.bin"), key=lambda p: int(p.stem[6:]))[0]
    _, sample = frame_sample(frame, DrawLog(pd.DataFrame({"step": [], "mass_kg": []}), UNIT_RATE))
    g = draw["setup"].geometry
    lo, hi = np.array([0.0, 0.0, -10.0]), np.array([g.length_x_m, g.length_y_m, g.top_m + 20.0])
    gamma = 0.02
    x0 = sample.positions_m
    x1 = x0.copy()
    x1[:, 0] = np.mod(x0[:, 0] + gamma * x0[:, 2], g.length_x_m)  # wrapped like LIGGGHTS positions
    F, valid = deformation_gradients(x0, x1, lo, hi, (True, True, False), n_neighbours=12)
    assert valid.mean() > 0.95
    expected = np.eye(3)
    expected[0, 2] = gamma
    np.testing.assert_allclose(F[valid], np.broadcast_to(expected, F[valid].shape), atol=1e-9)
    np.testing.assert_allclose(shear_strain_increment(F[valid]), gamma, rtol=1e-9)
