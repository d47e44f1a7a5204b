"""Samples of the uncertain inputs follow their distributions and correlations; bad correlations are
refused naming key and value."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from cavefrag.config import validate_config
from cavefrag.core.schema import load_schema
from cavefrag.studies.uncertainty.inputs import derived_xi, resolve_inputs
from cavefrag.studies.uncertainty.sampling import correlation_matrix, posterior_correlations, sample_inputs
from tests.studies.mines import BACKANALYSIS, refused, with_inputs


@pytest.mark.parametrize(
    ("correlations", "fragments"),
    [
        ([{"inputs": ["ore.a_pct", "ore.b_t_per_kwh"], "coefficient": 1.5}], ["coefficient", "1.5"]),
        ([{"inputs": ["ore.a_pct", "ore.b_t_per_kwh"], "coefficient": -1.2}], ["coefficient", "-1.2"]),
        ([{"inputs": ["ore.a_pct", "ore.b_t_per_kwh"], "coefficient": -1.0}], ["coefficient", "sample one"]),
        (
            [{"inputs": ["ore.a_pct", "mine.bulk_porosity"], "coefficient": 0.5}],
            ["mine.bulk_porosity", "not an uncertain"],
        ),
        ([{"inputs": ["ore.a_pct", "ore.a_pct"], "coefficient": 0.5}], ["with itself"]),
        (
            [
                {"inputs": ["ore.a_pct", "ore.b_t_per_kwh"], "coefficient": 0.9},
                {"inputs": ["ore.b_t_per_kwh", "ore.hardin.n_b"], "coefficient": 0.9},
                {"inputs": ["ore.a_pct", "ore.hardin.n_b"], "coefficient": -0.9},
            ],
            ["not positive definite"],
        ),
    ],
)
def test_bad_correlations_are_refused(base, correlations, fragments):
    inputs = {
        "ore.a_pct": {"distribution": "uniform", "low": 55.0, "high": 70.0},
        "ore.b_t_per_kwh": {"distribution": "uniform", "low": 0.8, "high": 1.0},
        "ore.hardin.n_b": {"distribution": "uniform", "low": 0.8, "high": 1.2},
    }
    refused(with_inputs(base, inputs, correlations), *fragments)


def test_samples_follow_their_distributions_and_correlation(base):
    inputs = {
        "ore.a_pct": {"distribution": "normal", "sd": 3.0, "low": 40.0, "high": 90.0},
        "ore.b_t_per_kwh": {"distribution": "lognormal", "log_sd": 0.1, "high": 5.0},
        "cave.air_gap_m": {"distribution": "triangular", "low": 10.0, "high": 40.0},
        "ore.hardin.n_b": {"distribution": "uniform", "low": 0.8, "high": 1.2},
    }
    correlations = [{"inputs": ["ore.a_pct", "ore.b_t_per_kwh"], "coefficient": -0.8}]
    cfg = validate_config(with_inputs(base, inputs, correlations))
    items = resolve_inputs(cfg, load_schema())
    samples = sample_inputs(items, correlation_matrix(cfg, items), 2048, seed=3)
    rows = samples.values[samples.band_rows]
    assert samples.values.shape == (2048 * (4 + 2), 4)
    a, b, gap, n_b = rows.T
    assert abs(a.mean() - 62.0) < 0.05 and abs(a.std() - 3.0) < 0.05
    assert abs(np.median(b) - 0.9) < 0.005 and abs(np.log(b).std() - 0.1) < 0.002
    assert abs(gap.mean() - (10.0 + 20.0 + 40.0) / 3.0) < 0.1  # the triangle's mean, mode = config's 20 m
    assert abs(n_b.mean() - 1.0) < 0.002 and n_b.min() >= 0.8 and n_b.max() <= 1.2
    spearman = stats.spearmanr(a, b).statistic
    assert -0.82 < spearman < -0.76  # Gaussian copula ρ = −0.8: Spearman 6/π asin(ρ/2) = −0.786


def test_point_distributions_give_the_config_values(base):
    inputs = {
        "ore.a_pct": {"distribution": "normal", "sd": 0.0},
        "cave.air_gap_m": {"distribution": "uniform", "low": 20.0, "high": 20.0},
        "ore.hardin.strength_pa": {"distribution": "lognormal", "log_sd": 0.0},
    }
    cfg = validate_config(with_inputs(base, inputs))
    items = resolve_inputs(cfg, load_schema())
    samples = sample_inputs(items, correlation_matrix(cfg, items), 16, seed=1)
    np.testing.assert_array_equal(samples.values, np.tile([62.0, 20.0, 3.0e7], (samples.values.shape[0], 1)))


def test_from_backanalysis_samples_the_fitted_inputs_from_the_posterior_with_its_correlation(base):
    cfg = validate_config(base)
    derived = derived_xi(None, BACKANALYSIS)
    inputs = {
        item.key: item for item in resolve_inputs(cfg, load_schema(), xi_nominal=0.05, xi_derived=derived)
    }
    assert inputs["primary_psd.x50_m"].distribution.kind == "posterior"  # the fit updated its prior
    assert (
        inputs["ore.hardin.strength_pa"].distribution.kind == "lognormal"
    )  # not in the marginals: its prior
    extra = posterior_correlations(cfg, derived)
    assert extra == [{"inputs": ["cave.shear_efficiency_xi", "primary_psd.x50_m"], "coefficient": 0.6}]
    items = list(inputs.values())
    samples = sample_inputs(items, correlation_matrix(cfg, items, extra), 256, seed=3)
    xi, x50 = np.log(samples.column("cave.shear_efficiency_xi")), np.log(samples.column("primary_psd.x50_m"))
    assert np.corrcoef(xi, x50)[0, 1] == pytest.approx(0.6, abs=0.08)
