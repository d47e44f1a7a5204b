"""The `uncertainty.inputs` config section: bad specs are refused naming key and value; the inputs
resolve, the derived ξ ones from the result files; an overlay replaces an input whole."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.config import validate_config
from cavefrag.core.schema import load_schema
from cavefrag.studies.uncertainty.inputs import derived_xi, resolve_inputs
from tests.studies.mines import BACKANALYSIS, REPO, refused, with_inputs


def test_default_mine_spec_is_valid_and_resolves(base):
    cfg = validate_config(base)
    inputs = resolve_inputs(cfg, load_schema(), xi_nominal=0.05, xi_derived=derived_xi(None, BACKANALYSIS))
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


def test_derived_xi_from_the_result_files():
    calibration = {"xi_b": 0.3255, "xi_b_se": 1.6e-4, "flag": "ok"}
    derived = derived_xi({"breakage_calibration": calibration, "study_xi": {"xi_b": 0.0905}}, BACKANALYSIS)
    assert derived["from_shear_cell"] == {"mean": 0.3255, "sd": 1.6e-4}
    xi = derived["from_backanalysis"]["posteriors"]["cave.shear_efficiency_xi"]
    # the median sits at the middle node; the distribution is the posterior's own (no normal reading)
    assert xi.ppf(np.array([0.5]))[0] == pytest.approx(0.05, rel=1e-12)
    assert xi.support() == pytest.approx((0.05 / 2.25, 0.1125), rel=1e-12)
    assert derived["from_backanalysis"]["correlations"] == {"primary_psd.x50_m": 0.6}
    with pytest.raises(ValueError, match="identified"):
        derived_xi(None, {**BACKANALYSIS, "identifiable": False, "message": "flat posterior"})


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
