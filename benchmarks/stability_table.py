"""Stability where the methods fail (issue 8 item 3, docs/design.md §10): every failure mode run directly.

    .venv/bin/python benchmarks/stability_table.py

Nine cases, each driven to where its method fails, on small inputs and tiny real LIGGGHTS decks (the CI
shear cell; the CI cave sector cut to one drawpoint and 40 m of column): a few seconds in all. For
each run the table gives what is expected (refused with a one-line error, flagged, or finite and
mass-conserving), what was observed in this run, and the pytest node id that pins the behaviour.
Writes benchmarks/results/stability.csv and benchmarks/results/stability.md; exits 1 if an observed
outcome does not match its expectation.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from cavefrag.cave import memory
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.runs import HangUpError, run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.checks import size_class_count
from cavefrag.comminution.circuit import run_flowsheet
from cavefrag.comminution.compression import HardinParameters, compression_breakage, largest_size_m
from cavefrag.comminution.devices import Crusher, Grizzly, Screen
from cavefrag.comminution.drops import OreBin, TransferPoint
from cavefrag.config import load_config, validate_config
from cavefrag.hybrid.backanalysis import fit_xi, predicted_passing_at, synthetic_measured
from cavefrag.liggghts.timestep import check_timestep
from cavefrag.shear_cell import attrition
from cavefrag.shear_cell.runs import run_compaction
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
CI = REPO / "config" / "ci.yaml"
STABILITY = "tests/test_stability.py::"
CAVE = "tests/cave/test_stability_cave.py::"
GRID = psd.sieve_series(4.0, 1e-4)
PRIMARY = psd.rosin_rammler(GRID, 0.6, 1.1)


@dataclass(frozen=True)
class Row:
    case: str
    method: str
    input: str
    expected: str
    observed: str
    test: str
    pattern: str  # what ``observed`` must match (checked, not written)


def outcome(run: Callable[[], str]) -> str:
    """What ``run`` returned, or the error it raised on one line (temporary paths left out)."""
    try:
        return run()
    except Exception as error:
        text = " ".join(str(error).split())
        return f"{type(error).__name__}: " + re.sub(r" \((log|screen): [^)]*\)", "", text)


def mass_report(products: np.ndarray, feed: np.ndarray) -> str:
    """Finite / mass / never coarser, for rows of products from one feed."""
    finite = bool(np.all(np.isfinite(products)))
    error = float(np.max(np.abs(products.sum(axis=-1) - 1.0)))
    coarser = float(np.max(psd.passing(feed) - psd.passing(products), initial=0.0))
    return f"finite {finite}; |mass − 1| ≤ {error:.1e}; coarser than feed by ≤ {max(coarser, 0.0):.1e}"


def ore() -> OreBreakage:
    return OreBreakage.from_config(load_config(CI)["ore"])


# -- 1 ---------------------------------------------------------------------------------------------


def timestep_rows(work: Path) -> list[Row]:
    cfg = load_config(CI)
    shear = ShearCellSetup.from_config(dem_params(cfg))
    bad_shear = copy.deepcopy(dem_params(cfg))
    bad_shear["shear_cell"]["timestep_s"] = 5e-5
    bad_cave = copy.deepcopy(cfg)
    bad_cave["cave"]["dem"]["timestep_s"] = 0.01
    cave = tiny_cave()

    def forced_shear() -> str:
        reckless = dataclasses.replace(shear, timestep_s=40 * shear.timestep_s)
        run_compaction(reckless, 24.8e3, work / "shear", work / "shear" / "compact.log")
        return "ran to the end"

    def forced_cave() -> str:
        reckless = dataclasses.replace(cave, timestep_s=30 * cave.timestep_s)
        (work / "cave_blow").mkdir()
        run_settle(reckless, work / "cave_blow", work / "cave_blow" / "settle.log")
        return "settled"

    refused = r"^ValueError: .*largest allowed timestep is"
    return [
        Row(
            "1 timestep",
            "shear cell setup",
            "shear_cell.timestep_s = 5e-5 s",
            "refused before running",
            outcome(lambda: str(ShearCellSetup.from_config(bad_shear))),
            "tests/shear_cell/test_shear_cell_liggghts.py::test_oversized_timestep_is_refused_before_running",
            refused,
        ),
        Row(
            "1 timestep",
            "config validation (cave)",
            "cave.dem.timestep_s = 0.01 s",
            "refused before running",
            outcome(lambda: str(validate_config(bad_cave)) and "accepted"),
            "tests/cave/test_checks.py::"
            "test_bad_cave_value_is_refused_with_key_and_value[cave.dem.timestep_s-0.01-the largest allowed "
            "timestep is]",
            r"^ConfigError: config key 'cave.dem.timestep_s' = 0.01: .*largest allowed",
        ),
        Row(
            "1 timestep",
            "LIGGGHTS shear cell, check bypassed",
            "40 × the timestep",
            "run fails with its ERROR",
            outcome(forced_shear),
            "tests/shear_cell/test_shear_cell_liggghts.py::"
            "test_unrefused_blow_up_fails_with_the_liggghts_error",
            r"^LiggghtsError: LIGGGHTS failed: ERROR",
        ),
        Row(
            "1 timestep",
            "LIGGGHTS cave settle, check bypassed",
            "30 × the timestep",
            "run fails with its ERROR",
            outcome(forced_cave),
            f"{CAVE}test_a_forced_timestep_far_past_the_critical_time_fails_with_the_liggghts_error",
            r"^LiggghtsError: LIGGGHTS failed: ERROR: Lost atoms",
        ),
        Row(
            "1 timestep",
            "check_timestep",
            "a critical time of inf (zero modulus)",
            "refused",
            outcome(lambda: str(check_timestep(1e-6, {"Rayleigh time": math.inf}, 0.2))),
            f"{STABILITY}test_a_timestep_no_finite_critical_time_vouches_for_is_refused[infinite-limit]",
            r"^ValueError: the Rayleigh time must be finite",
        ),
    ]


# -- 2 ---------------------------------------------------------------------------------------------


def attrition_rows() -> list[Row]:
    r_m, kn = 1.5e-3, 2.5e3
    rng = np.random.default_rng(20030101)
    per_particle = rng.lognormal(-0.02, 0.2, 300)
    strain = 0.5 * np.arange(1, 101)
    uneven = 0.015 * kn * r_m**2 * per_particle * rng.lognormal(-0.125, 0.5, (100, 300))
    even = np.full((100, 7), 1e-5)

    def fit(work: np.ndarray, xi: float) -> str:
        f = attrition.fit_attrition(strain, work, r_m, kn, xi)
        return (
            f"fit_flag {f.flag} (decay at end {f.decay_at_end:.2g}, relative rms vs work "
            f"{f.relative_rms_vs_work:.2g})"
        )

    node = f"{STABILITY}test_a_decay_lost_in_round_off_or_absent_is_flagged_no_decay"
    return [
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "uneven slip work, ξ = 1",
            "flagged not_exponential",
            fit(uneven, 1.0),
            f"{STABILITY}test_a_non_exponential_decay_is_flagged_and_an_exact_one_is_not",
            r"^fit_flag not_exponential",
        ),
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "uneven slip work, ξ = 0.001",
            "ok",
            fit(uneven, 0.001),
            f"{STABILITY}test_a_non_exponential_decay_is_flagged_and_an_exact_one_is_not",
            r"^fit_flag ok",
        ),
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "uniform slip work, ξ = 1e-13",
            "flagged no_decay",
            fit(even, 1e-13),
            f"{node}[tiny-xi-round-off]",
            r"^fit_flag no_decay",
        ),
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "no slip work (no shear)",
            "flagged no_decay",
            fit(np.zeros_like(even), 0.1),
            f"{node}[no-slip-work]",
            r"^fit_flag no_decay",
        ),
    ]


# -- 3, 4 ------------------------------------------------------------------------------------------


def breakage_rows(rock: OreBreakage) -> list[Row]:
    energies = np.array([0.0, 1e-300, 1.0, 1e3, 1e6, 1e300, np.inf])
    products = impact_breakage(GRID, np.broadcast_to(PRIMARY, (energies.size, GRID.n)), energies, rock)
    monotone = bool(np.all(np.diff(psd.passing(products), axis=0) >= -1e-12))
    unchanged = bool(np.array_equal(products[0], PRIMARY))
    t10_end = float(rock.t10_pct(np.inf, 1.0))
    observed = (
        f"{mass_report(products, PRIMARY)}; finer with E: {monotone}; E = 0 unchanged: {unchanged}; "
        f"t10(∞) = {t10_end:g} % = A"
    )
    node = f"{STABILITY}test_impact_breakage_from_zero_to_infinite_energy_is_finite_conserving_and_monotone"
    return [
        Row(
            "3 t10 saturation",
            "JK impact breakage (eq. 2)",
            "E = 0, 1e-300, 1, 1e3, 1e6, 1e300, ∞ J/kg",
            "finite, mass conserved, monotone; t10 → A",
            observed,
            f"{node}[jk-no_t1_knot]",
            r"^finite True; \|mass − 1\| ≤ \d\.\de-1[3-9]; .*finer with E: True; E = 0 unchanged: True",
        ),
    ]


def hardin_rows() -> list[Row]:
    rock = HardinParameters(strength_pa=20e6, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
    stresses = [0.0, 1e-300, 1.0, 20e6, 1e12, 1e300]
    fractal = psd.fractal(GRID, float(largest_size_m(GRID, PRIMARY)), 2.5)
    envelope = np.maximum(psd.passing(fractal), psd.passing(PRIMARY))
    rows = []
    for void in (1e-300, 0.6, 1e6):
        products = np.stack([compression_breakage(GRID, PRIMARY, s, void, rock) for s in stresses])
        beyond = float(np.max(psd.passing(products) - envelope))
        rows.append(
            Row(
                "4 Hardin extremes",
                "Hardin B_r + fractal shift",
                f"σ_oct = 0 … 1e300 Pa, e = {void:g}",
                "finite, mass conserved, between feed and fractal grading",
                f"{mass_report(products, PRIMARY)}; finer than the envelope by ≤ {max(beyond, 0.0):.1e}",
                f"{STABILITY}test_hardin_compression_at_extreme_stress_stays_between_the_feed_and_the_fractal_"
                f"grading[{void!r}]",
                r"^finite True; \|mass − 1\| ≤ .*envelope by ≤ 0\.0e\+00",
            )
        )
    rows.append(
        Row(
            "4 Hardin extremes",
            "Hardin B_r",
            "e = 0",
            "refused",
            outcome(lambda: str(compression_breakage(GRID, PRIMARY, 1e6, 0.0, rock))),
            f"{STABILITY}test_hardin_limits_of_the_void_ratio_and_refused_inputs",
            r"^ValueError: void_ratio must be finite and > 0, got 0.0",
        )
    )
    return rows


# -- 5, 6 ------------------------------------------------------------------------------------------


def crusher_rows(rock: OreBreakage) -> list[Row]:
    def crush(k1: float, k2: float, t10: float = 20.0) -> str:
        with np.errstate(all="raise"):
            product = Crusher(name="cone", ore=rock, k1_m=k1, k2_m=k2, t10_pct=t10).apply(GRID, PRIMARY)
        return mass_report(product[None, :], PRIMARY) + "; no floating-point warning"

    node = f"{STABILITY}test_a_crusher_with_k1_"
    ok = r"^finite True; \|mass − 1\| ≤ .*no floating-point warning"
    return [
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K1 = K2 = 0.1 m",
            "refused",
            outcome(lambda: crush(0.1, 0.1)),
            f"{node}not_below_k2_is_refused[k1-equals-k2]",
            r"^ValueError: crusher 'cone': k1_m \(0.1\) must be",
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K1 = 0.2 m > K2 = 0.1 m",
            "refused",
            outcome(lambda: crush(0.2, 0.1)),
            f"{node}not_below_k2_is_refused[k1-above-k2]",
            r"^ValueError: crusher 'cone': k1_m \(0.2\) must be smaller",
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K2 = next float above K1 = 0.1 m",
            "sharp classifier",
            outcome(lambda: crush(0.1, float(np.nextafter(0.1, 1.0)))),
            f"{node}close_to_k2_is_the_sharp_classifier[next-float]",
            ok,
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K1 = 1e-300 m, K2 − K1 subnormal",
            "sharp classifier",
            outcome(lambda: crush(1e-300, float(np.nextafter(1e-300, 1.0)))),
            f"{node}close_to_k2_is_the_sharp_classifier[subnormal-gap]",
            ok,
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "t10 = 1e-12 % (1 − B_jj C_j → 0)",
            "mass conserved",
            outcome(lambda: crush(0.1, 0.3, 1e-12)),
            f"{STABILITY}test_a_crusher_that_breaks_little_out_of_a_class_keeps_mass[1e-12-t1_knot]",
            ok,
        ),
    ]


def empty_class_rows(rock: OreBreakage) -> list[Row]:
    devices = [
        Screen(name="screen", d50c_m=0.2, alpha=3.0, bypass=0.1),
        Grizzly(
            name="grizzly",
            d50c_m=0.5,
            alpha=3.0,
            oversize=(Crusher(name="breaker", ore=rock, k1_m=0.3, k2_m=0.8, t10_pct=10.0),),
        ),
        Crusher(name="crusher", ore=rock, k1_m=0.1, k2_m=0.3, t10_pct=20.0),
        TransferPoint(name="transfer", ore=rock, drop_height_m=5.0, count=2),
        OreBin(name="bin", ore=rock, drop_height_m=10.0),
    ]
    gappy = PRIMARY.copy()
    gappy[1::2] = 0.0
    feeds = [np.eye(GRID.n)[0], np.eye(GRID.n)[GRID.n // 2], np.eye(GRID.n)[-1], gappy / gappy.sum()]
    products = np.stack([d.apply(GRID, f) for f in feeds for d in devices])
    coarser = max(
        float(np.max(psd.passing(f) - psd.passing(d.apply(GRID, f)))) for f in feeds for d in devices
    )
    error = float(np.max(np.abs(products.sum(axis=1) - 1.0)))
    finite = bool(np.all(np.isfinite(products)))
    observed = f"finite {finite}; |mass − 1| ≤ {error:.1e}; coarser ≤ {max(coarser, 0.0):.1e}"
    top = psd.summary_statistics(GRID, np.eye(GRID.n)[0])
    return [
        Row(
            "6 empty classes",
            "every device (screen, grizzly + breaker, crusher, transfer, bin)",
            "all mass in the top, a middle or the pan class; every other class empty",
            "finite, mass conserved",
            observed,
            f"{STABILITY}test_every_device_takes_feeds_with_empty_classes[crusher-all-in-top]",
            r"^finite True; \|mass − 1\| ≤ (0\.0e\+00|\d\.\de-1[2-9]); coarser ≤ (0\.0e\+00|\d\.\de-1[2-9])$",
        ),
        Row(
            "6 empty classes",
            "run_flowsheet",
            "zero-mass stream",
            "refused",
            outcome(lambda: str(run_flowsheet(GRID, np.zeros(GRID.n), devices))),
            f"{STABILITY}test_a_zero_mass_stream_is_refused_by_every_device_and_the_circuit[crusher]",
            r"^ValueError: feed mass fractions must sum to 1, got 0.0$",
        ),
        Row(
            "6 empty classes",
            "size_at_passing (P80)",
            "zero-mass stream (was: 4 m, the top sieve)",
            "refused",
            outcome(lambda: f"{psd.size_at_passing(GRID, np.zeros(GRID.n), 0.8):g} m"),
            f"{STABILITY}test_p50_p80_and_passing_of_a_stream_that_is_not_a_psd_are_refused[zero-mass]",
            r"^ValueError: size_at_passing PSD mass fractions must sum to 1, got 0.0",
        ),
        Row(
            "6 empty classes",
            "summary_statistics (P50, P80)",
            "30 % of a PSD (was: P80 = 2.4e8 m)",
            "refused",
            outcome(lambda: str(psd.summary_statistics(GRID, 0.3 * PRIMARY))),
            f"{STABILITY}test_p50_p80_and_passing_of_a_stream_that_is_not_a_psd_are_refused[unnormalised]",
            r"^ValueError: .*must sum to 1, got 0.3",
        ),
        Row(
            "6 empty classes",
            "summary_statistics (P50, P80)",
            "all mass in the top class [2.83, 4) m",
            "inside the class",
            f"P50 {top['p50_m']:.3g} m, P80 {top['p80_m']:.3g} m",
            f"{STABILITY}test_p50_and_p80_of_all_mass_in_one_class_lie_inside_that_class[top]",
            r"^P50 3\.\d+ m, P80 3\.\d+ m",
        ),
    ]


# -- 7 ---------------------------------------------------------------------------------------------


def backanalysis_rows() -> list[Row]:
    grid = psd.sieve_series(3.0, 0.005).upper_m
    sieves = np.geomspace(1.6, 0.02, 12)

    def passing(xi: float, c: float = 0.8) -> np.ndarray:
        return 1.0 - np.exp(-np.log(2.0) * (grid / (c / (1.0 + 20.0 * xi))) ** 1.2)

    measured = [synthetic_measured(predicted_passing_at(grid, passing(0.05), sieves), sieves, 0.01, seed=1)]

    def fitted(predict: Callable[[float], np.ndarray]) -> str:
        fit = fit_xi(predict, measured, grid)
        xi = "None" if fit.xi is None else f"{fit.xi:.3g}"
        return f"identifiable {fit.identifiable}, ξ {xi}: {fit.message}"

    def curved(curvature: float) -> Callable[[float], np.ndarray]:
        return lambda xi: passing(0.05, 0.8 * (1 + curvature * (math.log10(xi) - math.log10(0.05)) ** 2))[
            None, :
        ]

    return [
        Row(
            "7 flat misfit",
            "fit_xi (profile interval)",
            "prediction independent of ξ",
            "not identifiable, no optimum",
            fitted(lambda xi: passing(0.05)[None, :]),
            "tests/hybrid/test_backanalysis.py::test_flat_misfit_is_not_identifiable[independent]",
            r"^identifiable False, ξ None: .*no optimum reported",
        ),
        Row(
            "7 flat misfit",
            "fit_xi (profile interval)",
            "minimum at ξ = 0.05, misfit varies ~20 % over [1e-4, 1]",
            "not identifiable, interval open at both ends",
            fitted(curved(1e-3)),
            f"{STABILITY}test_a_nearly_flat_misfit_with_an_interior_minimum_is_not_a_false_optimum[nearly-flat]",
            r"^identifiable False, .*\[open, open\].*not identifiable",
        ),
        Row(
            "7 flat misfit",
            "fit_xi (profile interval)",
            "the same, curved (misfit × 65)",
            "identifiable, closed interval",
            fitted(curved(3e-2)),
            f"{STABILITY}test_a_nearly_flat_misfit_with_an_interior_minimum_is_not_a_false_optimum[curved]",
            r"^identifiable True, ξ 0.05: .*interval \[0\.0\d+, 0\.\d+\]",
        ),
    ]


# -- 8 ---------------------------------------------------------------------------------------------


def tiny_cave() -> CaveSetup:
    cfg = load_config(CI)
    cfg["cave"]["sector"].update(drawpoints_x=1, drawpoints_y=1, column_height_m=40.0)
    cfg["cave"]["dem"].update(settle_s=20.0)
    cfg["mine"]["report_months"] = [0.5, 1.0]
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    return dataclasses.replace(setup, draw_months=0.01, event_steps=50)


def hang_up_rows(work: Path) -> list[Row]:
    setup = tiny_cave()
    (work / "settle").mkdir()
    run_settle(setup, work / "settle", work / "settle.log")
    flowing = run_draw(setup, work / "settle", work / "ok", work / "ok.log")
    hung = dataclasses.replace(setup, extraction_height_m=0.01)

    def hang() -> str:
        try:
            run_draw(hung, work / "settle", work / "hung", work / "hung.log")
        except HangUpError as error:
            return f"HangUpError: {error} [{error.summary['events']} events run]"
        return "completed"

    node = f"{CAVE}test_a_drawpoint_whose_flow_stops_fails_the_draw_with_its_month"
    return [
        Row(
            "8 hang-up",
            "LIGGGHTS cave draw",
            "one drawpoint, 0.01 month",
            "completes",
            f"slowest drawpoint at month {flowing['slowest_month']:.3g} after {flowing['events']} events",
            node,
            r"^slowest drawpoint at month 0\.0[1-9]",
        ),
        Row(
            "8 hang-up",
            "LIGGGHTS cave draw",
            "the same, extraction zone empty (flow stopped)",
            "draw fails naming the drawpoint; bounded loop",
            outcome(hang),
            node,
            r"^HangUpError: the draw stopped after (\d+) of at most \1 events with drawpoint 0 at month 0 ",
        ),
    ]


# -- 9 ---------------------------------------------------------------------------------------------


def memory_rows() -> list[Row]:
    default = load_config(REPO / "config" / "config.yaml")
    absurd = copy.deepcopy(default)
    absurd["cave"]["sector"].update(
        drawpoints_x=8,
        drawpoints_y=8,
        spacing_x_m=60.0,
        spacing_y_m=60.0,
        column_height_m=600.0,
        element_radius_m=0.2,
    )
    setup = CaveSetup.from_config(settle_params(default), draw_params(default))
    estimate = memory.estimate_memory(
        setup, size_class_count(default["size_classes"]), default["cave"]["dem"]["ranks"]
    )
    machine = memory.machine_memory_bytes() / memory.GIB
    return [
        Row(
            "9 memory",
            "config validation (cave sector)",
            "8 × 8 drawpoints, 600 m column, 0.2 m elements",
            "refused with the estimate",
            outcome(lambda: str(validate_config(absurd)) and "accepted"),
            f"{STABILITY}test_an_absurd_sector_is_refused_at_validation_with_the_estimate_and_nothing_allocated",
            r"^ConfigError: config key 'cave.sector.element_radius_m' = 0.2: the cave run needs ≈ .* GiB",
        ),
        Row(
            "9 memory",
            "config validation (cave sector)",
            "the default sector (config.yaml)",
            "accepted",
            outcome(
                lambda: (
                    bool(validate_config(default))
                    and f"accepted: needs {estimate.describe()} of {machine:.3g} GiB"
                )
            ),
            f"{STABILITY}test_the_memory_estimate_scales_with_the_elements_and_the_size_classes",
            r"^accepted: needs ≈ 0\.\d+ GiB",
        ),
        Row(
            "9 memory",
            "config validation (size classes)",
            "bottom_m = 1e-296 m at ratio 1.05",
            "refused before any grid",
            outcome(
                lambda: (
                    str(
                        validate_config(
                            default | {"size_classes": {"top_m": 5.0, "bottom_m": 1e-296, "ratio": 1.05}}
                        )
                    )
                    and "accepted"
                )
            ),
            "tests/config/test_validation.py::test_too_many_size_classes_are_rejected_before_allocation"
            "[{'bottom_m': 1e-296, 'ratio': 1.05}]",
            r"^ConfigError: config key 'size_classes.bottom_m' = 1e-296: gives \d+ size classes",
        ),
    ]


def markdown(table: pd.DataFrame) -> str:
    def cell(text: str) -> str:
        text = str(text).replace("|", "\\|")
        return text if len(text) <= 220 else text[:217] + "…"

    lines = [
        "# Stability where the methods fail (benchmarks/stability_table.py)",
        "",
        "Each failure mode of issue 8 item 3, run directly on small inputs and tiny real LIGGGHTS decks. "
        "*Observed* is this run's outcome (errors shortened to 220 characters; full text in stability.csv); "
        "*test* is the pytest node that fails if the behaviour regresses.",
        "",
        "| case | method | input | expected | observed | test |",
        "|---|---|---|---|---|---|",
    ]
    for row in table.itertuples(index=False):
        test = f"`{row.test}`"
        lines.append(
            "| "
            + " | ".join(
                [
                    cell(row.case),
                    cell(row.method),
                    cell(row.input),
                    cell(row.expected),
                    cell(row.observed),
                    test,
                ]
            )
            + " |"
        )
    return "\n".join(lines) + "\n"


def main() -> int:
    rock = ore()
    with tempfile.TemporaryDirectory(prefix="cavefrag_stability_") as tmp:
        work = Path(tmp)
        rows = [
            *timestep_rows(work),
            *attrition_rows(),
            *breakage_rows(rock),
            *hardin_rows(),
            *crusher_rows(rock),
            *empty_class_rows(rock),
            *backanalysis_rows(),
            *hang_up_rows(work),
            *memory_rows(),
        ]
    failed = [row for row in rows if not re.search(row.pattern, row.observed)]
    table = pd.DataFrame([{k: v for k, v in dataclasses.asdict(r).items() if k != "pattern"} for r in rows])
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    table.to_csv(out / "stability.csv", index=False)
    (out / "stability.md").write_text(markdown(table))
    for row in rows:
        print(f"[{'ok ' if row not in failed else 'BAD'}] {row.case} | {row.input} | {row.observed[:150]}")
    print(
        f"wrote {out / 'stability.csv'} and {out / 'stability.md'}; {len(failed)} of {len(rows)} unexpected"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
