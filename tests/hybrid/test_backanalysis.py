"""Back-analysis of ξ (cavefrag.hybrid.backanalysis) on closed-form toy predictors with known answers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

from cavefrag.comminution import psd
from cavefrag.comminution.compression import HardinParameters
from cavefrag.hybrid.backanalysis import fit_xi, misfit_function, predicted_passing_at, synthetic_measured
from cavefrag.hybrid.measured import MeasuredPSD
from cavefrag.hybrid.products import CaveMaterial, ElementLoading, cave_products
from tests.stability_cases import FLAT_MISFIT, NEARLY_FLAT_MISFIT

GRID = psd.sieve_series(3.0, 0.005).upper_m  # descending prediction sieves
SIZES = np.geomspace(1.6, 0.02, 12)  # measured sieves, mostly between grid sieves
XI_TRUE = 0.05


def rosin_rammler(d, xi, c=0.8, k=20.0, n=1.2):
    """Toy prediction: P(d) = 1 − exp(−ln2 (d/x50)^n), x50 = c/(1 + kξ) falling smoothly with ξ."""
    return 1.0 - np.exp(-np.log(2.0) * (np.asarray(d) / (c / (1.0 + k * xi))) ** n)


def predict_one(xi):
    return rosin_rammler(GRID, xi)[None, :]


def measured_at(xi, noise_sd, seed, sizes=SIZES, predict=predict_one, window=0):
    truth = predicted_passing_at(GRID, predict(xi)[window], sizes)
    return synthetic_measured(truth, sizes, noise_sd, seed, note=f"from xi = {xi}")


def width(fit):
    return fit.interval_high - fit.interval_low


# -- interpolation ---------------------------------------------------------------------------------


def test_interpolation_is_linear_in_log_size_with_safe_ends():
    top, bottom = GRID[0], GRID[-1]
    cum = 0.2 + 0.8 * np.log10(GRID / bottom) / np.log10(top / bottom)  # linear in log10(size)
    inside = np.geomspace(bottom, top, 17)[1:-1] * 1.01
    expected = 0.2 + 0.8 * np.log10(inside / bottom) / np.log10(top / bottom)
    np.testing.assert_allclose(predicted_passing_at(GRID, cum, inside), expected, rtol=0, atol=1e-13)
    np.testing.assert_allclose(predicted_passing_at(GRID, cum, GRID), cum, rtol=0, atol=1e-15)  # at sieves
    np.testing.assert_array_equal(predicted_passing_at(GRID, cum, [top * 1.001, 50.0]), [1.0, 1.0])
    below = np.array([bottom / 2, bottom / 10])  # linear in size to 0 at size 0
    np.testing.assert_allclose(predicted_passing_at(GRID, cum, below), [0.1, 0.02], rtol=1e-14)
    negative = cum - 0.3  # a (bad) prediction below 0 at the bottom never extrapolates below 0
    assert predicted_passing_at(GRID, negative, bottom / 2) == 0.0


@pytest.mark.parametrize(
    ("grid", "cum", "sizes", "message"),
    [
        (GRID[::-1], np.zeros(GRID.size), [0.1], "strictly descending"),
        (GRID, np.zeros(GRID.size - 1), [0.1], "finite values"),
        (GRID, np.full(GRID.size, np.nan), [0.1], "finite values"),
        (GRID, np.zeros(GRID.size), [0.0], "sizes must be finite and > 0"),
    ],
)
def test_interpolation_refuses_bad_input(grid, cum, sizes, message):
    with pytest.raises(ValueError, match=message):
        predicted_passing_at(grid, cum, sizes)


def test_misfit_is_the_sum_of_squared_passing_residuals():
    m = measured_at(XI_TRUE, 0.02, seed=3)
    pred = rosin_rammler(GRID, 0.1)
    expected = np.sum((m.passing - predicted_passing_at(GRID, pred, m.sizes_m)) ** 2)
    assert misfit_function(predict_one, [m], GRID)(0.1) == pytest.approx(expected, rel=1e-14)
    assert misfit_function(predict_one, [m], GRID)(0.1) > 1e-4


# -- closed form: prediction linear in ln ξ -> exact least squares and t interval ----------------


def test_linear_in_log_xi_gives_the_closed_form_estimate_and_interval():
    y = np.array([0.97, 0.9, 0.8, 0.62, 0.5, 0.33, 0.2, 0.15, 0.06, 0.02])
    g = np.linspace(0.01, 0.05, y.size)
    noise = np.array([0.01, -0.02, 0.005, 0.015, -0.01, 0.0, 0.02, -0.015, 0.01, -0.005])
    c = y + noise - g * math.log(XI_TRUE)
    idx = np.arange(2, 2 + y.size)
    full_c, full_g = np.zeros(GRID.size), np.zeros(GRID.size)
    full_c[idx], full_g[idx] = c, g
    measured = MeasuredPSD(GRID[idx], y)  # on grid sieves: interpolation exact

    def predict(xi):
        return (full_c + full_g * math.log(xi))[None, :]

    fit = fit_xi(predict, [measured], GRID)
    theta = np.sum(g * (y - c)) / np.sum(g**2)
    s_min = np.sum((y - c - g * theta) ** 2)
    n = y.size
    half = math.sqrt(stats.f.ppf(0.95, 1, n - 1) * s_min / (n - 1) / np.sum(g**2))
    assert half == pytest.approx(stats.t.ppf(0.975, n - 1) * math.sqrt(s_min / (n - 1) / np.sum(g**2)))
    assert fit.xi == pytest.approx(math.exp(theta), rel=1e-8)
    assert fit.interval_low == pytest.approx(math.exp(theta - half), rel=1e-8)
    assert fit.interval_high == pytest.approx(math.exp(theta + half), rel=1e-8)
    assert fit.misfit_min == pytest.approx(s_min, rel=1e-10)
    assert fit.misfit_threshold == pytest.approx(s_min * (1 + stats.f.ppf(0.95, 1, n - 1) / (n - 1)))
    assert fit.residual_sd == pytest.approx(math.sqrt(s_min / (n - 1)))
    assert fit.n_points == n and fit.identifiable and not fit.at_bound


# -- (a) recovery on the Rosin–Rammler toy ----------------------------------------------------------


def test_zero_noise_recovers_xi_exactly():
    fit = fit_xi(predict_one, [measured_at(XI_TRUE, 0.0, seed=0)], GRID)
    assert fit.xi == pytest.approx(XI_TRUE, rel=1e-4)
    assert fit.identifiable and not fit.at_bound
    assert fit.interval_low <= fit.xi <= fit.interval_high
    assert width(fit) < 1e-5 * XI_TRUE


def test_noisy_fit_covers_the_truth_with_a_narrow_bounded_interval():
    m = measured_at(XI_TRUE, 0.01, seed=11)
    assert m.synthetic
    fit = fit_xi(predict_one, [m], GRID)
    assert fit.identifiable and not fit.at_bound
    assert fit.interval_low < XI_TRUE < fit.interval_high
    assert width(fit) < 0.25 * XI_TRUE
    assert 0.005 < fit.residual_sd < 0.02
    assert fit.message.startswith(f"ξ = {fit.xi:.4g}, 95% interval [")


def test_interval_coverage_is_close_to_nominal():
    hits = sum(
        fit.interval_low <= XI_TRUE <= fit.interval_high
        for fit in (fit_xi(predict_one, [measured_at(XI_TRUE, 0.01, seed)], GRID) for seed in range(100))
    )
    assert 88 <= hits <= 99  # nominal 95 (binomial sd ≈ 2.2); 100 would mean far too wide


# -- (b) not identifiable ---------------------------------------------------------------------------


@pytest.mark.parametrize("dependence", [0.0, 1e-7], ids=FLAT_MISFIT.ids())
def test_flat_misfit_is_not_identifiable(dependence):
    def predict(xi):
        return rosin_rammler(GRID, XI_TRUE, c=0.8 * (1 + dependence * xi))[None, :]

    fit = fit_xi(predict, [measured_at(XI_TRUE, 0.01, seed=1)], GRID)
    assert fit.identifiable is False and fit.xi is None
    assert fit.interval_low is None and fit.interval_high is None
    assert "not identifiable" in fit.message and "no optimum" in fit.message
    assert json.loads(json.dumps(fit.to_json(), allow_nan=False))["xi"] is None


@pytest.mark.parametrize(
    ("curvature", "identifiable"), [(1e-3, False), (3e-2, True)], ids=NEARLY_FLAT_MISFIT.ids()
)
def test_a_nearly_flat_misfit_with_an_interior_minimum_is_not_a_false_optimum(curvature, identifiable):
    """The misfit has its minimum at ξ = 0.05 but varies by ~20 % over [1e-4, 1]: under the 95 %
    threshold everywhere, the interval is open at both ends and the optimum is noise."""

    def predict(xi):
        c = 0.8 * (1.0 + curvature * (math.log10(xi) - math.log10(XI_TRUE)) ** 2)
        return rosin_rammler(GRID, XI_TRUE, c=c)[None, :]

    fit = fit_xi(predict, [measured_at(XI_TRUE, 0.01, seed=1)], GRID)
    assert fit.identifiable is identifiable
    if identifiable:
        assert fit.interval_low < XI_TRUE < fit.interval_high
    else:
        assert fit.interval_low is None and fit.interval_high is None
        assert "not identifiable" in fit.message and "open, open" in fit.message


# -- (c) optimum on a bound; interval open on one side ----------------------------------------------


def test_optimum_on_the_upper_bound_is_flagged_and_open_above():
    fit = fit_xi(predict_one, [measured_at(2.0, 0.01, seed=2)], GRID, bounds=(1e-4, 1.0))
    assert fit.xi == 1.0 and fit.at_bound and not fit.identifiable
    assert fit.interval_high is None
    assert 0.5 < fit.interval_low < 1.0
    assert "upper search bound" in fit.message and f"ξ ≥ {fit.interval_low:.4g}" in fit.message


def test_optimum_on_the_lower_bound_is_flagged_and_open_below():
    coarser = MeasuredPSD(SIZES, rosin_rammler(SIZES, 0.0, c=1.0))  # coarser than any ξ ≥ 0 gives
    fit = fit_xi(predict_one, [coarser], GRID, bounds=(1e-3, 1.0))
    assert fit.xi == 1e-3 and fit.at_bound and not fit.identifiable
    assert fit.interval_low is None
    assert "lower search bound" in fit.message


def test_interior_optimum_with_an_interval_open_below():
    fit = fit_xi(predict_one, [measured_at(1e-5, 0.01, seed=0)], GRID)
    assert fit.identifiable and fit.at_bound
    assert 1e-4 < fit.xi < fit.interval_high < 0.01
    assert fit.interval_low is None and "interval open below" in fit.message


# -- (d) interval width scales with noise -----------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1])
def test_interval_width_is_proportional_to_noise_for_one_draw(seed):
    widths = [width(fit_xi(predict_one, [measured_at(XI_TRUE, sd, seed)], GRID)) for sd in (1e-3, 2e-3, 4e-3)]
    np.testing.assert_allclose(np.array(widths[1:]) / widths[:-1], 2.0, rtol=0.01)


def test_mean_interval_width_doubles_with_noise():
    def mean_width(sd):
        return np.mean([width(fit_xi(predict_one, [measured_at(XI_TRUE, sd, s)], GRID)) for s in range(30)])

    assert mean_width(0.01) / mean_width(0.005) == pytest.approx(2.0, rel=0.1)


# -- (e) several windows ---------------------------------------------------------------------------


def predict_two(xi):
    return np.stack([rosin_rammler(GRID, xi), rosin_rammler(GRID, xi, c=0.5, k=10.0, n=0.9)])


def test_two_windows_add_their_misfits_and_are_fitted_together():
    sizes_b = np.geomspace(1.0, 0.01, 8)
    a = measured_at(XI_TRUE, 0.01, seed=5, predict=predict_two, window=0)
    b = measured_at(XI_TRUE, 0.01, seed=6, sizes=sizes_b, predict=predict_two, window=1)
    joint = fit_xi(predict_two, [a, b], GRID)
    alone_a = fit_xi(lambda xi: predict_two(xi)[:1], [a], GRID)
    alone_b = fit_xi(lambda xi: predict_two(xi)[1:], [b], GRID)
    np.testing.assert_allclose(joint.scan_misfit, alone_a.scan_misfit + alone_b.scan_misfit, rtol=1e-13)
    assert joint.n_points == 20 and joint.n_windows == 2
    assert joint.interval_low < XI_TRUE < joint.interval_high
    assert width(joint) < max(width(alone_a), width(alone_b))
    exact = [measured_at(XI_TRUE, 0.0, 0, predict=predict_two, window=w) for w in (0, 1)]
    assert fit_xi(predict_two, exact, GRID).xi == pytest.approx(XI_TRUE, rel=1e-4)


def test_prediction_of_the_wrong_shape_is_refused():
    m = measured_at(XI_TRUE, 0.0, 0)
    with pytest.raises(ValueError, match=r"predict\(0\.0001\) returned shape \(1, \d+\); expected \(2, "):
        fit_xi(predict_one, [m, m], GRID)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(bounds=(0.5, 0.1)), "0 < low < high"),
        (dict(bounds=(0.0, 1.0)), r"bounds\[0\] must be finite and > 0, got 0.0"),
        (dict(n_scan=2), "n_scan must be an integer ≥ 3, got 2"),
        (dict(confidence=1.0), r"confidence must be in \(0, 1\), got 1.0"),
    ],
)
def test_bad_fit_settings_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        fit_xi(predict_one, [measured_at(XI_TRUE, 0.0, 0)], GRID, **kwargs)


def test_to_json_is_plain_json():
    fit = fit_xi(predict_one, [measured_at(XI_TRUE, 0.01, seed=4)], GRID, n_scan=9)
    data = json.loads(json.dumps(fit.to_json(), allow_nan=False))
    assert data["xi"] == fit.xi and data["interval_high"] == fit.interval_high
    assert len(data["scan_xi"]) == 9 and data["scan_xi"][0] == 1e-4 and data["scan_xi"][-1] == 1.0
    assert data["bounds"] == [1e-4, 1.0] and data["identifiable"] is True


# -- synthetic measured curves ---------------------------------------------------------------------


def test_synthetic_curve_is_prediction_plus_seeded_noise_clipped_and_monotone():
    pred = rosin_rammler(SIZES, XI_TRUE)
    m = synthetic_measured(pred, SIZES, 0.05, seed=42, note="from xi = 0.05")
    raw = pred + np.random.default_rng(42).normal(0.0, 0.05, SIZES.size)
    np.testing.assert_array_equal(m.passing, np.minimum.accumulate(np.clip(raw, 0.0, 1.0)))
    assert np.any(raw > 1.0) or np.any(np.diff(raw) > 0)  # this draw needed the clipping/monotone step
    assert m.synthetic and m.comments[0].startswith("SYNTHETIC: made by cavefrag from xi = 0.05")
    assert "sd 0.05" in m.comments[0] and "seed 42" in m.comments[0]
    again = synthetic_measured(pred[::-1], SIZES[::-1], 0.05, seed=42)  # input order does not matter
    np.testing.assert_array_equal(again.passing, m.passing)
    np.testing.assert_array_equal(synthetic_measured(pred, SIZES, 0.0, seed=1).passing, pred)
    assert not np.array_equal(synthetic_measured(pred, SIZES, 0.05, seed=43).passing, m.passing)


# -- through the real hybrid chain (impact → shear → compression) ----------------------------------


def test_fit_through_the_hybrid_chain_recovers_xi(grid, ore, primary):
    hardin = HardinParameters(strength_pa=3e7, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
    loading = ElementLoading(  # two drawn elements = two windows, different paths
        fall_height_m=np.array([20.0, 5.0]),
        normal_stress_pa=np.array([1e6, 3e6]),
        shear_strain=np.array([4.0, 2.0]),
        octahedral_stress_pa=np.array([4e6, 6e6]),
        void_ratio=np.array([0.6, 0.55]),
    )

    def predict(xi):
        material = CaveMaterial(ore, hardin, shear_efficiency_xi=xi, bulk_density_kg_m3=1620.0)
        return psd.passing(cave_products(grid, primary, loading, material)["drawpoint"])

    sizes = grid.upper_m[3:-4:2]
    exact = [
        synthetic_measured(predicted_passing_at(grid.upper_m, p, sizes), sizes, 0.0, 0)
        for p in predict(XI_TRUE)
    ]
    assert fit_xi(predict, exact, grid.upper_m).xi == pytest.approx(XI_TRUE, rel=1e-4)
    noisy = [synthetic_measured(m.passing, sizes, 0.005, seed) for seed, m in enumerate(exact)]
    fit = fit_xi(predict, noisy, grid.upper_m)
    assert (
        fit.identifiable and fit.interval_low < XI_TRUE < fit.interval_high and fit.n_points == 2 * sizes.size
    )
