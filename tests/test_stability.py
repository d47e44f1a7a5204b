"""Stability where the methods fail (issue 8 item 3, docs/design.md §10): each failure mode is refused with a
one-line error naming the value, or flagged in the output, never a silent wrong number.

The DEM cases (a forced timestep blow-up of the cave, a hung-up drawpoint) are real LIGGGHTS runs in
``tests/cave/test_stability_cave.py``; the shear cell's are in
``tests/shear_cell/test_shear_cell_liggghts.py``.
"""

from __future__ import annotations

import math
import os
import tracemalloc
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from cavefrag.cave import memory
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution import psd
from cavefrag.comminution.appearance import APPEARANCE_CONVENTIONS, appearance_matrix, break_psd
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.checks import size_class_count
from cavefrag.comminution.circuit import run_flowsheet
from cavefrag.comminution.compression import (
    HardinParameters,
    compression_breakage,
    largest_size_m,
    predicted_relative_breakage,
)
from cavefrag.comminution.devices import Crusher, Grizzly, Screen
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from cavefrag.config import ConfigError, load_config, validate_config
from cavefrag.hybrid.backanalysis import fit_xi
from cavefrag.liggghts.timestep import check_timestep
from cavefrag.shear_cell import attrition, lab
from cavefrag.shear_cell.breakage_calibration import LabMaterial
from cavefrag.shear_cell.study import StudyRun, fit_table, xi_b_summary
from tests.conftest import example_t_family
from tests.hybrid.test_backanalysis import GRID as XI_GRID
from tests.hybrid.test_backanalysis import XI_TRUE, measured_at, rosin_rammler
from tests.shear_cell.test_attrition import E_R2, KN, R_M, heterogeneous_run, uniform_run

REPO = Path(__file__).resolve().parent.parent
GRID = psd.sieve_series(4.0, 1e-4)
PRIMARY = psd.rosin_rammler(GRID, 0.6, 1.1)
ORE = OreBreakage(a_pct=62.0, b_t_per_kwh=0.9, t_family=example_t_family())
ROCK = HardinParameters(strength_pa=20e6, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
ROUND_OFF = 1e-12  # mass and ordering hold to this (mass_balance.MASS_TOLERANCE)


@contextmanager
def strict() -> Iterator[None]:
    """No warning (numpy overflow, divide, invalid; scipy) may pass silently."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def assert_psd(product: np.ndarray, feed: np.ndarray | None = None) -> None:
    """Finite, non-negative, mass 1 and (given a feed) never coarser than it."""
    assert np.all(np.isfinite(product)) and np.all(product >= 0.0)
    assert np.allclose(product.sum(axis=-1), 1.0, rtol=0.0, atol=ROUND_OFF)
    if feed is not None:
        assert np.all(psd.passing(product) >= psd.passing(feed) - ROUND_OFF)


# -- 1. timestep past the critical time --------------------------------------------------------------


@pytest.mark.parametrize(
    ("timestep", "limits", "message"),
    [
        (1e-3, {"Rayleigh time": 1e-3}, r"timestep 0.001 s exceeds 0.2 x the Rayleigh time .* 0.0002 s"),
        (float("nan"), {"Rayleigh time": 1e-3}, "timestep must be finite and > 0 s, got nan"),
        (1e-6, {"Rayleigh time": float("inf")}, "the Rayleigh time must be finite and > 0 s, got inf"),
        (1e-6, {"linear contact time": float("nan")}, "the linear contact time must be finite .* got nan"),
    ],
    ids=["past-the-limit", "nan-timestep", "infinite-limit", "nan-limit"],
)
def test_a_timestep_no_finite_critical_time_vouches_for_is_refused(timestep, limits, message):
    with pytest.raises(ValueError, match=message):
        check_timestep(timestep, limits, 0.2)
    check_timestep(1e-6, {"Rayleigh time": 1e-3}, 0.2)  # well inside: accepted


# -- 2. the attrition fit: not exponential, no decay ----------------------------------------------


def test_a_non_exponential_decay_is_flagged_and_an_exact_one_is_not():
    """Unequal slip work (Jensen) at ξ = 1 bends ⟨M⟩(W) away from an exponential; uniform work at the
    same ξ and a stronger decay is exactly exponential, so the flag is about the shape, not ξ."""
    strain, work = heterogeneous_run(n_samples=100, n_particles=300)
    bent = attrition.fit_attrition(strain, work, R_M, KN, 1.0)
    small = attrition.fit_attrition(strain, work, R_M, KN, 0.001)
    assert bent.relative_rms_vs_work > attrition.NOT_EXPONENTIAL_RELATIVE_RMS > small.relative_rms_vs_work
    assert bent.flag == "not_exponential" and small.flag == "ok"
    assert bent.omega_hat < 0.98 * small.omega_hat  # what the flag warns of: ω̂ biased low
    exact_strain, exact_work = uniform_run(w_j=2.0e-4)
    exact = attrition.fit_attrition(exact_strain, exact_work, R_M, KN, 1.0)
    assert exact.decay_at_end > bent.decay_at_end and exact.flag == "ok"


@pytest.mark.parametrize(
    ("xi", "w_j"), [(1e-13, 1e-5), (0.1, 0.0)], ids=["tiny-xi-round-off", "no-slip-work"]
)
def test_a_decay_lost_in_round_off_or_absent_is_flagged_no_decay(xi, w_j):
    strain, work = uniform_run(w_j=w_j)
    fit = attrition.fit_attrition(strain, work, R_M, KN, xi)
    assert fit.decay_at_end < attrition.NO_DECAY_MIN
    assert fit.flag == "no_decay"
    if w_j > 0.0:  # the reported rate is off the exact ξ w/(E ΔΓ) by far more than any other fit
        assert abs(fit.rate / (xi * w_j / (E_R2 * 0.5)) - 1.0) > 1e-5
    above = attrition.fit_attrition(strain, np.full_like(work, 1e-5), R_M, KN, 1e-6)
    assert above.decay_at_end > attrition.NO_DECAY_MIN and above.flag == "ok"  # small but resolved


def test_the_fits_table_carries_the_flag_and_omega_hat_uses_only_ok_fits():
    strain, work = heterogeneous_run(n_samples=100, n_particles=300)
    run = StudyRun(24.8e3, strain, work, np.full(work.shape[1], R_M), np.ones(work.shape[1]), KN)
    runs = {24.8e3: run}
    plan = [("xi", 1e-13, 24.8e3), ("xi", 1e-3, 24.8e3), ("xi", 1.0, 24.8e3)]
    fits, _ = fit_table(runs, plan, "kn_r2")
    assert fits.fit_flag.tolist() == ["no_decay", "ok", "not_exponential"]
    lab_strain, lab_fraction = lab.read_lab_data(lab.reference_lab_data_path())
    material = LabMaterial(ORE, 4.0e-3, 2.8e-3, "assumed")
    summary = xi_b_summary(fits, runs, lab_strain, lab_fraction, 24.8e3, material)
    assert summary["study_xi"]["omega_hat"] == fits.omega_hat[1]  # the ξ = 1e-13 fit is left out
    assert summary["study_xi"]["omega_hat_from_xi"] == [1e-3]
    assert summary["study_xi"]["fit_flag"] == {"1e-13": "no_decay", "0.001": "ok", "1": "not_exponential"}
    with pytest.raises(ValueError, match=r"no fit with ξ < 1 is flagged 'ok' \(ξ = 1e-13: no_decay\)"):
        xi_b_summary(fits.drop(index=[1, 2]), runs, lab_strain, lab_fraction, 24.8e3, material)


# -- 3. t10 at saturation and at zero energy ---------------------------------------------------------

ENERGIES_J_PER_KG = np.array([0.0, 1e-300, 1e-12, 1.0, 10.0, 1e2, 1e3, 1e4, 1e5, 1e6, 1e9, 1e300, np.inf])


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("size_effect", [None, 0.01], ids=["jk", "shi-kojovic"])
def test_impact_breakage_from_zero_to_infinite_energy_is_finite_conserving_and_monotone(
    convention, size_effect
):
    ore = OreBreakage(62.0, 0.9, example_t_family(), f_mat_kg_per_j_m=size_effect)
    feed = np.broadcast_to(PRIMARY, (ENERGIES_J_PER_KG.size, GRID.n))
    with strict():
        products = impact_breakage(GRID, feed, ENERGIES_J_PER_KG, ore, convention=convention)
    assert_psd(products, PRIMARY)
    np.testing.assert_array_equal(products[0], PRIMARY)  # E = 0 breaks nothing
    np.testing.assert_allclose(products[1], PRIMARY, rtol=0.0, atol=1e-15)  # E → 0 is continuous
    assert np.all(np.diff(psd.passing(products), axis=0) >= -ROUND_OFF)  # more energy, never coarser
    saturated = break_psd(PRIMARY, appearance_matrix(GRID, np.full(GRID.n, 62.0), ore.t_family,
                                                     convention=convention))  # fmt: skip
    np.testing.assert_allclose(products[-1], saturated, rtol=0.0, atol=ROUND_OFF)  # t10 → A
    np.testing.assert_array_equal(products[-2], products[-1])


# -- 4. Hardin compression at extreme stress and void ratio ------------------------------------------

STRESSES_PA = [0.0, 1e-300, 1.0, 1e3, 20e6, 2e10, 1e12, 1e300]
VOID_RATIOS = [1e-300, 1e-6, 0.6, 10.0, 1e6]


@pytest.mark.parametrize("void_ratio", VOID_RATIOS)
def test_hardin_compression_at_extreme_stress_stays_between_the_feed_and_the_fractal_grading(void_ratio):
    with strict():
        products = np.stack(
            [compression_breakage(GRID, PRIMARY, s, void_ratio, ROCK, 2.5) for s in STRESSES_PA]
        )
    assert_psd(products, PRIMARY)
    fractal = psd.fractal(GRID, float(largest_size_m(GRID, PRIMARY)), 2.5)
    envelope = np.maximum(psd.passing(fractal), psd.passing(PRIMARY))  # the finest it may get
    assert np.all(psd.passing(products) <= envelope + ROUND_OFF)
    assert np.all(np.diff(psd.passing(products), axis=0) >= -ROUND_OFF)  # more stress, never coarser
    np.testing.assert_array_equal(products[0], PRIMARY)  # σ_oct = 0 breaks nothing


def test_hardin_limits_of_the_void_ratio_and_refused_inputs():
    with strict():
        b_r = predicted_relative_breakage(np.array(STRESSES_PA[1:-1]), 1e-300, ROCK)
    assert np.all(b_r < 1e-290)  # e → 0 (no voids, κ = 1): no room to crush, up to σ_oct = 1e12 Pa
    with pytest.raises(ValueError, match=r"void_ratio must be finite and > 0, got 0\.0"):
        compression_breakage(GRID, PRIMARY, 1e6, 0.0, ROCK)
    with pytest.raises(ValueError, match="octahedral_stress_pa must be finite and ≥ 0 Pa, got inf"):
        compression_breakage(GRID, PRIMARY, math.inf, 0.6, ROCK)


# -- 5. crusher with K1 ≈ K2 ----------------------------------------------------------------------


def crusher(k1_m: float, k2_m: float, t10_pct: float = 20.0, appearance: str | None = None) -> Crusher:
    return Crusher(name="cone", ore=ORE, k1_m=k1_m, k2_m=k2_m, t10_pct=t10_pct, appearance=appearance)


@pytest.mark.parametrize(
    ("k1", "k2"),
    [(0.1, 0.1), (0.2, 0.1)],
    ids=["k1-equals-k2", "k1-above-k2"],
)
def test_a_crusher_with_k1_not_below_k2_is_refused(k1, k2):
    with pytest.raises(
        ValueError, match=rf"crusher 'cone': k1_m \({k1}\) must be smaller than k2_m \({k2}\)"
    ):
        crusher(k1, k2)


@pytest.mark.parametrize(
    ("k1", "k2"),
    [
        (0.1, 0.1 * (1 + 1e-12)),
        (0.1, float(np.nextafter(0.1, 1.0))),
        (1e-300, float(np.nextafter(1e-300, 1.0))),
    ],
    ids=["relative-1e-12", "next-float", "subnormal-gap"],
)
def test_a_crusher_with_k1_close_to_k2_is_the_sharp_classifier(k1, k2):
    sizes = GRID.representative_m
    with strict():
        near = crusher(k1, k2)
        c = near.classification(sizes)
        product = near.apply(GRID, PRIMARY)
    np.testing.assert_array_equal(c, np.where(sizes <= k1, 0.0, 1.0))  # the step at K1 = K2
    assert_psd(product, PRIMARY)
    sharp = crusher(k1, k1 * (1.0 + 1e-6)).apply(GRID, PRIMARY)  # no class between K1 and K2 either
    np.testing.assert_allclose(product, sharp, rtol=0.0, atol=ROUND_OFF)


@pytest.mark.parametrize("appearance", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("t10", [1e-12, 1e-6, 1e-3, 100.0])
def test_a_crusher_that_breaks_little_out_of_a_class_keeps_mass(appearance, t10):
    """Small t10: 1 − B_jj C_j → 0, material recirculates ~1/(1 − B_jj) times; the solution must not
    cancel those large numbers (it lost 1e-3 of the mass at t10 = 1e-12 %)."""
    with strict():
        product = crusher(0.1, 0.3, t10, appearance).apply(GRID, PRIMARY)
    assert_psd(product, PRIMARY)
    assert np.all(product[GRID.representative_m >= 0.3] == 0.0)  # C = 1: all of it broken out


# -- 6. PSDs with empty classes and zero-mass streams --------------------------------------------

ONE_CLASS = {"top": 0, "middle": GRID.n // 2, "pan": GRID.n - 1}
DEVICES = [
    Screen(name="screen", d50c_m=0.2, alpha=3.0, bypass=0.1),
    Grizzly(name="grizzly", d50c_m=0.5, alpha=3.0,
            oversize=(Crusher(name="breaker", ore=ORE, k1_m=0.3, k2_m=0.8, t10_pct=10.0),)),
    Crusher(name="crusher", ore=ORE, k1_m=0.1, k2_m=0.3, t10_pct=20.0),
    TransferPoint(name="transfer", ore=ORE, drop_height_m=5.0, count=2),
    OreBin(name="bin", ore=ORE, drop_height_m=10.0),
    Stockpile(name="stockpile", ore=ORE, drop_height_m=0.0),
]  # fmt: skip


def feeds() -> dict[str, np.ndarray]:
    gappy = PRIMARY.copy()
    gappy[1::2] = 0.0  # every other class empty
    out = {f"all-in-{name}": np.eye(GRID.n)[k] for name, k in ONE_CLASS.items()}
    return out | {"every-other-class-empty": gappy / gappy.sum()}


@pytest.mark.parametrize("feed_name", list(feeds()))
@pytest.mark.parametrize("device", DEVICES, ids=lambda d: d.name)
def test_every_device_takes_feeds_with_empty_classes(device, feed_name):
    feed = feeds()[feed_name]
    with strict():
        product = device.apply(GRID, feed)
    assert_psd(product, feed)
    if feed_name == "all-in-pan":
        np.testing.assert_allclose(product, feed, rtol=0.0, atol=ROUND_OFF)  # nothing is finer than the pan


@pytest.mark.parametrize("device", DEVICES, ids=lambda d: d.name)
def test_a_zero_mass_stream_is_refused_by_every_device_and_the_circuit(device):
    with pytest.raises(ValueError, match=rf"{device.name}' feed mass fractions must sum to 1, got 0.0"):
        device.apply(GRID, np.zeros(GRID.n))
    with pytest.raises(ValueError, match=r"^feed mass fractions must sum to 1, got 0\.0$"):
        run_flowsheet(GRID, np.zeros(GRID.n), [device])


class Untouchable:
    """An oversize device that must not be given a (zero-mass) stream."""

    name = "untouchable"

    def apply(self, grid: psd.SizeGrid, retained: np.ndarray) -> np.ndarray:
        raise AssertionError(f"an oversize device was called with {retained.sum()!r} of mass")


def test_a_screen_with_no_oversize_mass_never_calls_its_oversize_devices():
    sharp = Grizzly(name="sharp", d50c_m=0.5, alpha=800.0, oversize=(Untouchable(),))
    fine = np.eye(GRID.n)[-1]
    assert sharp.split(GRID, fine)[1].sum() == 0.0  # e^{α(1−x)} overflows: exactly nothing oversize
    with strict():
        np.testing.assert_array_equal(sharp.apply(GRID, fine), fine)


@pytest.mark.parametrize("name", list(ONE_CLASS))
def test_p50_and_p80_of_all_mass_in_one_class_lie_inside_that_class(name):
    k = ONE_CLASS[name]
    stats = psd.summary_statistics(GRID, np.eye(GRID.n)[k])
    for key in ("p50_m", "p80_m"):
        assert GRID.lower_m[k] <= stats[key] <= GRID.upper_m[k]
    assert stats["p50_m"] < stats["p80_m"]


@pytest.mark.parametrize(
    ("retained", "message"),
    [
        (np.zeros(GRID.n), "must sum to 1, got 0.0"),
        (0.3 * PRIMARY, "must sum to 1, got 0.3"),
        (np.full(GRID.n, np.nan), "contains non-finite values"),
        (np.eye(GRID.n - 1)[0], f"the PSD has {GRID.n - 1} classes, the grid {GRID.n}"),
    ],
    ids=["zero-mass", "unnormalised", "nan-row", "wrong-grid"],
)
def test_p50_p80_and_passing_of_a_stream_that_is_not_a_psd_are_refused(retained, message):
    """These returned the top sieve (4 m) for a zero-mass stream and 2.4e8 m for 30 % of a PSD."""
    for helper in (
        lambda: psd.size_at_passing(GRID, retained, 0.8),
        lambda: psd.summary_statistics(GRID, retained),
        lambda: psd.passing_at(GRID, retained, 0.01),
    ):
        with pytest.raises(ValueError, match=message):
            helper()


# -- 7. back-analysis with a flat misfit -----------------------------------------------------------


@pytest.mark.parametrize(
    ("curvature", "identifiable"), [(1e-3, False), (3e-2, True)], ids=["nearly-flat", "curved"]
)
def test_a_nearly_flat_misfit_with_an_interior_minimum_is_not_a_false_optimum(curvature, identifiable):
    """The misfit has its minimum at ξ = 0.05 but varies by ~20 % over [1e-4, 1]: under the 95 %
    threshold everywhere, the interval is open at both ends and the optimum is noise."""

    def predict(xi):
        c = 0.8 * (1.0 + curvature * (math.log10(xi) - math.log10(XI_TRUE)) ** 2)
        return rosin_rammler(XI_GRID, XI_TRUE, c=c)[None, :]

    fit = fit_xi(predict, [measured_at(XI_TRUE, 0.01, seed=1)], XI_GRID)
    assert fit.identifiable is identifiable
    if identifiable:
        assert fit.interval_low < XI_TRUE < fit.interval_high
    else:
        assert fit.interval_low is None and fit.interval_high is None
        assert "not identifiable" in fit.message and "open, open" in fit.message


# -- 9. an element or size-class count past the machine's memory -----------------------------------


def config_with(**sector) -> dict:
    cfg = load_config(REPO / "config" / "config.yaml")
    cfg["cave"]["sector"].update(sector)
    return cfg


def estimate_of(cfg: dict) -> memory.MemoryEstimate:
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    return memory.estimate_memory(setup, size_class_count(cfg["size_classes"]), cfg["cave"]["dem"]["ranks"])


def test_an_absurd_sector_is_refused_at_validation_with_the_estimate_and_nothing_allocated():
    absurd = config_with(drawpoints_x=8, drawpoints_y=8, spacing_x_m=60.0, spacing_y_m=60.0,
                         column_height_m=600.0, element_radius_m=0.2)  # fmt: skip
    tracemalloc.start()
    with pytest.raises(ConfigError) as error:
        validate_config(absurd)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    text = str(error.value)
    assert "\n" not in text
    assert text.startswith("config key 'cave.sector.element_radius_m' = 0.2: the cave run needs ≈ ")
    assert "GiB for 2.53e+09 elements" in text and "GiB of memory this machine has" in text
    assert peak < 100e6  # counted, not allocated (the run would need ≈ 1e4 GiB)


def test_the_memory_estimate_scales_with_the_elements_and_the_size_classes():
    default = estimate_of(config_with())
    finer = estimate_of(config_with(element_radius_m=0.75))
    assert default.total_bytes < 2 * memory.GIB  # the default sector fits a laptop
    validate_config(config_with())  # and passes validation here
    ratio = (finer.elements) / default.elements
    assert 7.0 < ratio < 9.0  # half the radius, 8 × the elements
    base = default.ranks * memory.DEM_BASE_BYTES_PER_RANK
    assert (finer.dem_bytes - base) / (default.dem_bytes - base) == pytest.approx(ratio, rel=0.01)
    many = memory.estimate_memory(CaveSetup.from_config(*_params(config_with())), 200)
    assert many.product_bytes > 1.5e9  # 2048 elements × 2.7 × 200² float64 per chunk


def _params(cfg: dict) -> tuple:
    return settle_params(cfg), draw_params(cfg)


def test_check_memory_names_the_key_of_the_largest_part():
    default = estimate_of(config_with())
    memory.check_memory(default, 8 * 2**30, 1.5, 1e-4)  # 8 GiB machine: fits
    with pytest.raises(ValueError, match=r"^config key 'cave.sector.element_radius_m' = 1.5: .* 0.25 GiB"):
        memory.check_memory(default, 2**28, 1.5, 1e-4)
    many = memory.estimate_memory(CaveSetup.from_config(*_params(config_with())), 200)
    with pytest.raises(ValueError, match=r"^config key 'size_classes.bottom_m' = 1e-05: .*200 size classes"):
        memory.check_memory(many, 2**30, 1.5, 1e-5)


def test_the_machine_memory_is_the_physical_memory_or_a_lower_limit():
    physical = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert 0 < memory.machine_memory_bytes() <= physical


@pytest.mark.parametrize("energy", [float("nan"), -1.0])
def test_a_nan_or_negative_specific_energy_is_refused_by_both_t10_laws(energy: float) -> None:
    """A NaN energy once came out as a NaN PSD (then a misleading 'loses mass'); Shi–Kojovic took a
    negative energy as 0."""
    from cavefrag.comminution.t10 import t10_jk_pct, t10_shi_kojovic_pct

    with pytest.raises(ValueError, match="specific energy must be ≥ 0 J/kg"):
        t10_jk_pct([1.0, energy], 50.0, 1.0)
    with pytest.raises(ValueError, match="specific energy must be ≥ 0 J/kg"):
        t10_shi_kojovic_pct([1.0, energy], 0.1, 50.0, 0.01)
    assert np.isfinite(t10_jk_pct([np.inf], 50.0, 1.0)).all()
