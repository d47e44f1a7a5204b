"""The `uncertainty` config section: bad specs are refused naming key and value; samples follow their
distributions and correlations."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from cavefrag.config import ConfigError, validate_config
from cavefrag.core.schema import load_schema
from cavefrag.studies.uncertain_inputs import (
    MASS_OUTSIDE_TOLERANCE,
    correlation_matrix,
    derived_xi,
    posterior_correlations,
    posterior_distribution,
    resolve_inputs,
    sample_inputs,
)

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def base() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def with_inputs(base: dict, inputs: dict, correlations: list | None = None, **section) -> dict:
    cfg = copy.deepcopy(base)
    cfg["uncertainty"] = {"inputs": inputs, **section}
    if correlations is not None:
        cfg["uncertainty"]["correlations"] = correlations
    return cfg


def refused(cfg: dict, *fragments: str) -> str:
    with pytest.raises(ConfigError) as caught:
        validate_config(cfg)
    message = str(caught.value)
    for fragment in fragments:
        assert fragment in message, message
    return message


BACK = {
    "identifiable": True,
    "message": "ξ = 0.05 …",
    "marginals": {
        "cave.shear_efficiency_xi": {
            "values": [0.05 * 1.5**k for k in range(-2, 3)],
            "mass": [0.05, 0.2, 0.5, 0.2, 0.05],
        },
        "primary_psd.x50_m": {"values": [0.55, 0.6, 0.65, 0.7], "mass": [0.1, 0.4, 0.4, 0.1]},
    },
    "correlations": {"primary_psd.x50_m": 0.6},
}


def test_default_mine_spec_is_valid_and_resolves(base):
    cfg = validate_config(base)
    inputs = resolve_inputs(cfg, load_schema(), xi_nominal=0.05, xi_derived=derived_xi(None, BACK))
    assert len(inputs) == len(base["uncertainty"]["inputs"]) >= 10
    for item in inputs:
        low, high = item.distribution.support()
        assert item.allowed.holds(low) or item.distribution.kind in ("normal", "lognormal")
        assert low <= high


@pytest.mark.parametrize(
    ("inputs", "fragments"),
    [
        ({"ore.a_pct": {"distribution": "normal", "sd": -1.0}}, ["uncertainty.inputs.ore.a_pct.sd", "-1.0"]),
        (
            {"ore.a_pct": {"distribution": "uniform", "low": 70.0, "high": 50.0}},
            ["uncertainty.inputs.ore.a_pct.low", "70.0", "bounds reversed"],
        ),
        (
            {
                "ore.hardin.strength_pa": {
                    "distribution": "lognormal",
                    "log_sd": 0.3,
                    "low": 5.0e7,
                    "high": 1.0e7,
                }
            },
            ["uncertainty.inputs.ore.hardin.strength_pa.low", "bounds reversed"],
        ),
        (
            {"ore.colour": {"distribution": "uniform", "low": 1.0, "high": 2.0}},
            ["ore.colour", "unknown input"],
        ),
        (
            {"circuit.no_such_crusher.k1_m": {"distribution": "uniform", "low": 0.1, "high": 0.2}},
            ["circuit.no_such_crusher.k1_m", "no device 'no_such_crusher'"],
        ),
        (
            {"circuit.conveyors.k1_m": {"distribution": "uniform", "low": 0.1, "high": 0.2}},
            ["circuit.conveyors.k1_m", "unknown input"],  # a transfer has no K1
        ),
        (
            {"cave.shear_efficiency_xi": {"distribution": "uniform", "low": -0.1, "high": 0.2}},
            ["uncertainty.inputs.cave.shear_efficiency_xi", "uniform(-0.1, 0.2)", "outside the range [0, 1]"],
        ),
        (
            {"ore.a_pct": {"distribution": "uniform", "low": 0.0, "high": 50.0}},
            ["uncertainty.inputs.ore.a_pct", "outside the range (0, 100]"],
        ),
        (
            {"cave.shear_efficiency_xi": {"distribution": "normal", "sd": 0.05}},
            [
                "uncertainty.inputs.cave.shear_efficiency_xi",
                "normal(mean 0.05, sd 0.05)",
                "of its mass outside",
            ],
        ),
        (
            {"mine.bulk_porosity": {"distribution": "triangular", "low": 0.3, "high": 0.8}},
            ["uncertainty.inputs.mine.bulk_porosity", "outside the range [0.05, 0.7]"],
        ),
        (
            {"ore.a_pct": {"distribution": "triangular", "low": 50.0, "mode": 90.0, "high": 70.0}},
            ["uncertainty.inputs.ore.a_pct.mode", "90.0"],
        ),
        (
            {"ore.a_pct": {"distribution": "uniform", "low": 50.0}},
            ["uncertainty.inputs.ore.a_pct", "needs 'high'"],
        ),
        (
            {"ore.a_pct": {"distribution": "uniform", "low": 50.0, "high": 60.0, "sd": 1.0}},
            ["uncertainty.inputs.ore.a_pct.sd", "not a value of a uniform"],
        ),
        ({"ore.a_pct": {"distribution": "from_shear_cell"}}, ["uncertainty.inputs.ore.a_pct.distribution"]),
        (
            {"ore.a_pct": {"distribution": "gamma", "low": 1.0, "high": 2.0}},
            ["uncertainty.inputs.ore.a_pct.distribution", "gamma"],
        ),
        (
            {"primary_psd.b": {"distribution": "uniform", "low": 1.0, "high": 2.0}},
            ["uncertainty.inputs.primary_psd.b", "rosin_rammler"],
        ),
        (
            {"primary_psd.x50_m": {"distribution": "uniform", "low": 0.5, "high": 6.0}},
            ["uncertainty.inputs.primary_psd.x50_m", "outside the range (0, 5)"],
        ),
        (
            {"circuit.gyratory.k1_m": {"distribution": "uniform", "low": 0.1, "high": 0.4}},
            ["uncertainty.inputs.circuit.gyratory.k1_m", "K1 is not below K2 in"],
        ),
        (
            {
                "ore.a_times_b": {"distribution": "uniform", "low": 40.0, "high": 70.0},
                "ore.b_t_per_kwh": {"distribution": "uniform", "low": 0.5, "high": 1.0},
            },
            ["uncertainty.inputs.ore.a_times_b", "exceeds 100 %"],
        ),
        (
            {
                "ore.a_times_b": {"distribution": "uniform", "low": 40.0, "high": 50.0},
                "ore.a_pct": {"distribution": "uniform", "low": 50.0, "high": 60.0},
            },
            ["uncertainty.inputs.ore.a_times_b", "not both"],
        ),
    ],
)
def test_bad_specs_are_refused_naming_key_and_value(base, inputs, fragments):
    refused(with_inputs(base, inputs), *fragments)


def test_non_finite_spec_values_are_refused(base):
    refused(
        with_inputs(base, {"ore.a_pct": {"distribution": "normal", "sd": float("nan")}}),
        "ore.a_pct.sd",
        "nan",
    )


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


def test_samples_must_be_a_power_of_two(base):
    cfg = with_inputs(
        base, {"ore.a_pct": {"distribution": "uniform", "low": 55.0, "high": 70.0}}, samples=100
    )
    refused(cfg, "uncertainty.samples", "100", "power of 2")


def test_backanalysis_xi_needs_measured_sieving(base):
    cfg = with_inputs(base, {"cave.shear_efficiency_xi": {"distribution": "from_backanalysis"}})
    cfg["measured"] = {}
    refused(cfg, "from_backanalysis", "measured")


def test_a_normal_within_tolerance_is_truncated_at_the_range(base):
    # 4.9 sd above 0: below the tolerance, truncated at 0; its samples never leave [0, 1]
    cfg = validate_config(
        with_inputs(base, {"cave.shear_efficiency_xi": {"distribution": "normal", "sd": 0.0102}})
    )
    (item,) = resolve_inputs(cfg, load_schema())
    assert stats.norm.cdf(-0.05 / 0.0102) < MASS_OUTSIDE_TOLERANCE
    assert item.distribution.low == 0.0
    assert np.all(item.distribution.ppf(np.array([1e-12, 0.5, 1 - 1e-12])) >= 0.0)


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


def test_derived_xi_from_the_result_files():
    calibration = {"xi_b": 0.3255, "xi_b_se": 1.6e-4, "flag": "ok"}
    derived = derived_xi({"breakage_calibration": calibration, "study_xi": {"xi_b": 0.0905}}, BACK)
    assert derived["from_shear_cell"] == {"mean": 0.3255, "sd": 1.6e-4}
    xi = derived["from_backanalysis"]["posteriors"]["cave.shear_efficiency_xi"]
    # the median sits at the middle node; the distribution is the posterior's own (no normal reading)
    assert xi.ppf(np.array([0.5]))[0] == pytest.approx(0.05, rel=1e-12)
    assert xi.support() == pytest.approx((0.05 / 2.25, 0.1125), rel=1e-12)
    assert derived["from_backanalysis"]["correlations"] == {"primary_psd.x50_m": 0.6}
    with pytest.raises(ValueError, match="identified"):
        derived_xi(None, {**BACK, "identifiable": False, "message": "flat posterior"})


def test_the_posterior_quantiles_are_those_the_back_analysis_reports():
    from cavefrag.studies.joint_backanalysis import log_quantiles

    values = np.geomspace(0.001, 0.3, 41)
    mass = np.exp(-0.5 * ((np.log(values) - np.log(0.04)) / 0.5) ** 2)
    mass /= mass.sum()
    dist = posterior_distribution(values, mass)
    probs = (0.025, 0.5, 0.975)
    expected = np.exp(log_quantiles(np.log(values), mass, probs))
    assert np.allclose(dist.ppf(np.array(probs)), expected, rtol=1e-12)


def test_from_backanalysis_samples_the_fitted_inputs_from_the_posterior_with_its_correlation(base):
    cfg = validate_config(base)
    derived = derived_xi(None, BACK)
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


def test_an_overlay_replaces_an_inputs_distribution_whole_and_null_drops_it(tmp_path):
    from cavefrag.config import load_config

    overlay = tmp_path / "overlay.yaml"
    overlay.write_text(
        f"base: {REPO / 'config' / 'config.yaml'}\n"
        "uncertainty:\n  inputs:\n"
        "    ore.a_pct: {distribution: uniform, low: 55.0, high: 70.0}\n"  # the base's is a normal
        "    primary_psd.n: null\n"
    )
    inputs = load_config(overlay)["uncertainty"]["inputs"]
    assert inputs["ore.a_pct"] == {
        "distribution": "uniform",
        "low": 55.0,
        "high": 70.0,
    }  # no relative_sd kept
    assert inputs["primary_psd.n"] is None
    assert inputs["ore.b_t_per_kwh"]["relative_sd"] == 0.10  # the others stay the base's


def test_a_lognormal_about_a_zero_config_value_is_refused(base):
    cfg = with_inputs(base, {"cave.air_gap_m": {"distribution": "lognormal", "log_sd": 0.2}})
    cfg["cave"]["air_gap_m"] = 0.0
    refused(cfg, "uncertainty.inputs.cave.air_gap_m", "median > 0", "0.0")
