"""Hardin (1985) compression breakage and the fractal-grading PSD shift."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cavefrag.comminution import psd
from cavefrag.comminution.compression import (
    HARDIN_MIN_SIZE_M,
    HardinParameters,
    breakage_potential,
    compression_breakage,
    fractal_shift,
    largest_size_m,
    predicted_relative_breakage,
    relative_breakage,
    total_breakage,
)
from tests.comminution.builders import ROUND_OFF, STABILITY_GRID, STABILITY_PRIMARY, assert_finite_psd, strict

GRID = psd.sieve_series(2.0, 1e-4)
ROCK = HardinParameters(strength_pa=20e6, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
# coarse enough that the D = 2.5 fractal limit (d_max = 2 m) has a lower B_p (max B_r ≈ 0.10)
PRIMARY = psd.rosin_rammler(GRID, x50_m=0.8, n=1.5)


def test_breakage_potential_zero_below_no_200_sieve() -> None:
    grid = psd.sieve_series(1e-3, 1e-5)
    fine = np.where(grid.upper_m <= HARDIN_MIN_SIZE_M, 1.0, 0.0)
    fine /= fine.sum()
    assert breakage_potential(grid, fine) == 0.0
    coarse = np.zeros(grid.n)
    coarse[0] = 1.0
    assert breakage_potential(grid, coarse) > 0.0


def test_breakage_potential_single_class_is_log10_of_representative_size() -> None:
    for i, size in enumerate(GRID.representative_m):
        one = np.zeros(GRID.n)
        one[i] = 1.0
        expected = max(np.log10(size / 0.074e-3), 0.0)
        assert breakage_potential(GRID, one) == pytest.approx(expected, abs=1e-12)
    top = np.zeros(GRID.n)
    top[0] = 1.0  # class [1.414, 2) m, geometric mean 2 / 2**0.25 m
    assert breakage_potential(GRID, top) == pytest.approx(np.log10(2.0 / 2**0.25 / 0.074e-3))


def test_breakage_potential_is_linear_and_vectorised() -> None:
    other = psd.rosin_rammler(GRID, 0.05, 0.9)
    both = np.stack([PRIMARY, other])
    b = breakage_potential(GRID, both)
    assert b.shape == (2,)
    mixed = breakage_potential(GRID, 0.3 * PRIMARY + 0.7 * other)
    assert mixed == pytest.approx(0.3 * b[0] + 0.7 * b[1], abs=1e-12)


@pytest.mark.parametrize(
    ("stress_pa", "dimension"),
    [(1e5, 2.5), (5e5, 2.5), (1e6, 2.5), (2e6, 2.5), (5e6, 2.9), (2e7, 2.9)],
)
def test_total_breakage_matches_hardin_prediction(stress_pa: float, dimension: float) -> None:
    b_r = predicted_relative_breakage(stress_pa, 0.6, ROCK)
    shifted, w = fractal_shift(GRID, PRIMARY, b_r, dimension)
    assert 0.0 < w < 1.0  # not clipped, so the prediction must be met exactly
    b_p0 = breakage_potential(GRID, PRIMARY)
    assert total_breakage(GRID, PRIMARY, shifted) == pytest.approx(b_r * b_p0, abs=1e-10)
    assert relative_breakage(GRID, PRIMARY, shifted) == pytest.approx(b_r, abs=1e-10)
    np.testing.assert_allclose(
        compression_breakage(GRID, PRIMARY, stress_pa, 0.6, ROCK, dimension), shifted, atol=0.0
    )


def test_relative_breakage_zero_when_no_breakage_potential() -> None:
    grid = psd.sieve_series(1e-4, 1e-5)
    fine = psd.rosin_rammler(grid, 2e-5, 1.0)
    assert relative_breakage(grid, fine, fine) == 0.0
    shifted, w = fractal_shift(grid, fine, 0.5)
    assert w == 0.0
    np.testing.assert_array_equal(shifted, fine)


def test_no_shift_when_already_finer_than_fractal_limit() -> None:
    fine = psd.fractal(GRID, 2.0, 2.9)  # finer than the D = 2.5 grading at every sieve
    assert np.all(psd.passing(fine) >= psd.passing(psd.fractal(GRID, 2.0, 2.5)))
    shifted, w = fractal_shift(GRID, fine, 0.4)
    assert w == 0.0
    np.testing.assert_array_equal(shifted, fine)


def test_predicted_relative_breakage_limits_and_midpoint() -> None:
    assert predicted_relative_breakage(0.0, 0.6, ROCK) == 0.0
    small = predicted_relative_breakage(1.0, 0.6, ROCK)
    assert small == pytest.approx(1.0 / 20e6, rel=1e-6)  # S^n_b for S → 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        huge = predicted_relative_breakage(np.array([1e12, 1e300]), 0.6, ROCK)
        very_steep = HardinParameters(
            strength_pa=20e6, n_b=100.0, void_ratio_ref=0.6, void_ratio_exponent=1.0
        )
        steep_huge = predicted_relative_breakage(np.array([1e12, 1e300]), 3.0, very_steep)
        steep_tiny = predicted_relative_breakage(np.array([1e-300, 1.0]), 0.01, very_steep)
        zero = predicted_relative_breakage(np.array([0.0]), 2.0, ROCK)
    assert np.all(np.isfinite(huge)) and np.all(huge <= 1.0) and huge[0] > 0.9999
    assert zero[0] == 0.0
    np.testing.assert_array_equal(steep_huge, 1.0)
    assert np.all(np.isfinite(steep_tiny)) and np.all(steep_tiny >= 0.0) and steep_tiny[1] < 1e-300
    assert predicted_relative_breakage(20e6, 0.6, ROCK) == pytest.approx(0.5, abs=1e-15)
    steep = HardinParameters(strength_pa=20e6, n_b=3.0, void_ratio_ref=0.6, void_ratio_exponent=2.0)
    assert predicted_relative_breakage(20e6, 0.6, steep) == pytest.approx(0.5, abs=1e-15)
    assert predicted_relative_breakage(40e6, 0.6, steep) == pytest.approx(8.0 / 9.0)


def test_predicted_relative_breakage_monotone_in_stress_and_void_ratio() -> None:
    stress = np.logspace(3, 10, 200)
    b_stress = predicted_relative_breakage(stress, 0.6, ROCK)
    assert np.all(np.diff(b_stress) > 0.0)
    void = np.linspace(0.2, 1.5, 200)
    b_void = predicted_relative_breakage(10e6, void, ROCK)
    assert np.all(np.diff(b_void) > 0.0)
    no_void = HardinParameters(strength_pa=20e6, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=0.0)
    np.testing.assert_allclose(predicted_relative_breakage(10e6, void, no_void), 1.0 / 3.0)


def test_shift_rotates_about_largest_size_and_only_gets_finer() -> None:
    primary = psd.fractal(GRID, dmax_m=1.2, dimension=1.5)  # nothing in the top class [1.41, 2) m
    assert primary[0] == 0.0
    ultimate = psd.fractal(GRID, GRID.upper_m[1], 2.5)
    assert np.all(psd.passing(ultimate) >= psd.passing(primary))  # precondition for "only finer"
    for stress in (1e5, 1e6, 5e6, 20e6, 1e9):
        b_r = predicted_relative_breakage(stress, 0.6, ROCK)
        shifted, w = fractal_shift(GRID, primary, b_r)
        assert 0.0 < w <= 1.0
        assert shifted.sum() == pytest.approx(1.0, abs=1e-12)
        assert np.all(shifted >= 0.0)
        assert shifted[0] == 0.0
        assert np.all(psd.passing(shifted) >= psd.passing(primary) - 1e-15)


def test_extreme_stress_clips_to_fractal_grading() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b_r = predicted_relative_breakage(1e12, 0.6, ROCK)
        shifted, w = fractal_shift(GRID, PRIMARY, b_r)
    assert w == 1.0
    np.testing.assert_allclose(shifted, psd.fractal(GRID, GRID.upper_m[0], 2.5), atol=1e-15)
    assert np.all(np.isfinite(shifted)) and shifted.sum() == pytest.approx(1.0, abs=1e-12)
    # the fractal limit caps B_t below the prediction
    assert relative_breakage(GRID, PRIMARY, shifted) < b_r


def test_vectorised_over_elements_equals_per_element_calls() -> None:
    rng = np.random.default_rng(7)
    n_el = 1000
    stress = 10.0 ** rng.uniform(4.0, 8.0, n_el)
    void = rng.uniform(0.3, 1.0, n_el)
    primaries = np.stack(
        [
            psd.rosin_rammler(GRID, x, m)
            for x, m in zip(rng.uniform(0.05, 1.0, n_el), rng.uniform(0.7, 2.0, n_el), strict=True)
        ]
    )
    primaries[::3, :4] = 0.0  # different d_max per element
    primaries /= primaries.sum(axis=-1, keepdims=True)
    b_r = predicted_relative_breakage(stress, void, ROCK)
    shifted, w = fractal_shift(GRID, primaries, b_r)
    assert shifted.shape == primaries.shape and w.shape == (n_el,)
    for k in range(n_el):
        b_r_one = predicted_relative_breakage(stress[k], void[k], ROCK)
        one, w_one = fractal_shift(GRID, primaries[k], b_r_one)
        np.testing.assert_allclose(shifted[k], one, rtol=0.0, atol=1e-12)
        assert w[k] == pytest.approx(float(w_one), rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(
        compression_breakage(GRID, primaries, stress, void, ROCK), shifted, rtol=0.0, atol=0.0
    )


@settings(max_examples=200, deadline=None)
@given(
    weights=st.lists(st.floats(0.0, 1.0), min_size=GRID.n, max_size=GRID.n).filter(lambda v: sum(v) > 1e-3),
    log_stress=st.floats(-3.0, 13.0),
    void=st.floats(0.05, 3.0),
    dimension=st.floats(1.0, 2.99),
)
def test_random_psds_stay_valid(
    weights: list[float], log_stress: float, void: float, dimension: float
) -> None:
    primary = np.asarray(weights) / np.sum(weights)
    b_r = predicted_relative_breakage(10.0**log_stress, void, ROCK)
    shifted, w = fractal_shift(GRID, primary, b_r, dimension)
    assert 0.0 <= w <= 1.0
    assert np.all(shifted >= 0.0)
    assert shifted.sum() == pytest.approx(1.0, abs=1e-12)
    top = int(np.argmax(primary > 0.0))
    assert np.all(shifted[:top] == 0.0)
    fractal = psd.fractal(GRID, float(largest_size_m(GRID, primary)), dimension)
    envelope = np.maximum(psd.passing(fractal), psd.passing(primary))
    ultimate = psd.retained_from_passing(envelope)
    np.testing.assert_allclose(shifted, (1.0 - w) * primary + w * ultimate, rtol=0.0, atol=1e-14)
    assert np.all(psd.passing(shifted) >= psd.passing(primary) - 1e-14)  # only ever finer
    b_p0 = breakage_potential(GRID, primary)
    if 0.0 < w < 1.0:
        assert total_breakage(GRID, primary, shifted) == pytest.approx(b_r * b_p0, abs=1e-10)
    elif w == 0.0 and b_r * b_p0 > 0.0:  # already finer than the fractal limit everywhere
        assert breakage_potential(GRID, ultimate) >= b_p0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"strength_pa": -1.0}, r"strength_pa must be .*> 0, got -1\.0"),
        ({"strength_pa": 0.0}, r"strength_pa must be .*> 0, got 0\.0"),
        ({"n_b": 0.0}, r"n_b must be .*> 0, got 0\.0"),
        ({"n_b": -2.0}, r"n_b must be .*> 0, got -2\.0"),
        ({"void_ratio_ref": 0.0}, r"void_ratio_ref must be .*> 0, got 0\.0"),
        ({"void_ratio_exponent": -0.5}, r"void_ratio_exponent must be .*≥ 0, got -0\.5"),
    ],
)
def test_invalid_parameters(kwargs: dict[str, float], match: str) -> None:
    values = {"strength_pa": 20e6, "n_b": 1.0, "void_ratio_ref": 0.6, "void_ratio_exponent": 1.0}
    with pytest.raises(ValueError, match=match):
        HardinParameters(**(values | kwargs))


def test_invalid_arguments() -> None:
    with pytest.raises(ValueError, match=r"octahedral_stress_pa .* got -1\.0"):
        predicted_relative_breakage(np.array([1e6, -1.0]), 0.6, ROCK)
    with pytest.raises(ValueError, match=r"void_ratio .*> 0, got 0\.0"):
        predicted_relative_breakage(1e6, 0.0, ROCK)
    with pytest.raises(ValueError, match=r"void_ratio .*> 0, got -0\.2"):
        compression_breakage(GRID, PRIMARY, 1e6, -0.2, ROCK)
    with pytest.raises(ValueError, match=r"dimension must be in \(0, 3\), got 3\.0"):
        fractal_shift(GRID, PRIMARY, 0.1, dimension=3.0)
    with pytest.raises(ValueError, match=r"dimension must be in \(0, 3\), got 3\.5"):
        compression_breakage(GRID, PRIMARY, 1e6, 0.6, ROCK, dimension=3.5)
    with pytest.raises(ValueError, match=r"retained mass fractions must sum to 1, got 0\.(9|899)"):
        fractal_shift(GRID, 0.9 * PRIMARY, 0.1)
    with pytest.raises(ValueError, match=r"retained has a negative mass fraction"):
        fractal_shift(GRID, PRIMARY - 0.01 * (np.arange(GRID.n) == 0) * 30, 0.1)
    with pytest.raises(ValueError, match=r"target_relative_breakage must be in \[0, 1\]"):
        fractal_shift(GRID, PRIMARY, 1.5)
    with pytest.raises(ValueError, match=rf"retained must have {GRID.n} size classes"):
        breakage_potential(GRID, np.ones(3) / 3)


def test_largest_size_ignores_a_fitted_tail() -> None:
    # a Rosin–Rammler tail reaches the top sieve, but d_max is where 99 % passes
    primary = psd.rosin_rammler(GRID, 0.2, 1.2)
    d_max = float(largest_size_m(GRID, primary))
    assert primary[0] > 0.0 and d_max < GRID.upper_m[0]
    assert psd.passing_at(GRID, primary, d_max) >= 0.99
    assert psd.passing_at(GRID, primary, d_max / np.sqrt(2.0)) < 0.99


# --- stability: Hardin compression at extreme stress and void ratio ------------------------------


STRESSES_PA = [0.0, 1e-300, 1.0, 1e3, 20e6, 2e10, 1e12, 1e300]
VOID_RATIOS = [1e-300, 1e-6, 0.6, 10.0, 1e6]


@pytest.mark.parametrize("void_ratio", VOID_RATIOS)
def test_hardin_compression_at_extreme_stress_stays_between_the_feed_and_the_fractal_grading(void_ratio):
    with strict():
        products = np.stack(
            [
                compression_breakage(STABILITY_GRID, STABILITY_PRIMARY, s, void_ratio, ROCK, 2.5)
                for s in STRESSES_PA
            ]
        )
    assert_finite_psd(products, STABILITY_PRIMARY)
    fractal = psd.fractal(STABILITY_GRID, float(largest_size_m(STABILITY_GRID, STABILITY_PRIMARY)), 2.5)
    envelope = np.maximum(psd.passing(fractal), psd.passing(STABILITY_PRIMARY))  # the finest it may get
    assert np.all(psd.passing(products) <= envelope + ROUND_OFF)
    assert np.all(np.diff(psd.passing(products), axis=0) >= -ROUND_OFF)  # more stress, never coarser
    np.testing.assert_array_equal(products[0], STABILITY_PRIMARY)  # σ_oct = 0 breaks nothing


def test_hardin_limits_of_the_void_ratio_and_refused_inputs():
    with strict():
        b_r = predicted_relative_breakage(np.array(STRESSES_PA[1:-1]), 1e-300, ROCK)
    assert np.all(b_r < 1e-290)  # e → 0 (no voids, κ = 1): no room to crush, up to σ_oct = 1e12 Pa
    with pytest.raises(ValueError, match=r"void_ratio must be finite and > 0, got 0\.0"):
        compression_breakage(STABILITY_GRID, STABILITY_PRIMARY, 1e6, 0.0, ROCK)
    with pytest.raises(ValueError, match="octahedral_stress_pa must be finite and ≥ 0 Pa, got inf"):
        compression_breakage(STABILITY_GRID, STABILITY_PRIMARY, math.inf, 0.6, ROCK)
