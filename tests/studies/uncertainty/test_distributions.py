"""Distributions of the uncertain inputs: a normal within the tolerance is truncated at its key's range;
the back-analysis posterior has the quantiles the back-analysis reports."""

from __future__ import annotations

import numpy as np
from scipy import stats

from cavefrag.config import validate_config
from cavefrag.core.schema import load_schema
from cavefrag.studies.uncertainty.distributions import MASS_OUTSIDE_TOLERANCE, posterior_distribution
from cavefrag.studies.uncertainty.inputs import resolve_inputs
from tests.studies.mines import with_inputs


def test_a_normal_within_tolerance_is_truncated_at_the_range(base):
    # 4.9 sd above 0: below the tolerance, truncated at 0; its samples never leave [0, 1]
    cfg = validate_config(
        with_inputs(base, {"cave.shear_efficiency_xi": {"distribution": "normal", "sd": 0.0102}})
    )
    (item,) = resolve_inputs(cfg, load_schema())
    assert stats.norm.cdf(-0.05 / 0.0102) < MASS_OUTSIDE_TOLERANCE
    assert item.distribution.low == 0.0
    assert np.all(item.distribution.ppf(np.array([1e-12, 0.5, 1 - 1e-12])) >= 0.0)


def test_the_posterior_quantiles_are_those_the_back_analysis_reports():
    from cavefrag.studies.joint_backanalysis import log_quantiles

    values = np.geomspace(0.001, 0.3, 41)
    mass = np.exp(-0.5 * ((np.log(values) - np.log(0.04)) / 0.5) ** 2)
    mass /= mass.sum()
    dist = posterior_distribution(values, mass)
    probs = (0.025, 0.5, 0.975)
    expected = np.exp(log_quantiles(np.log(values), mass, probs))
    assert np.allclose(dist.ppf(np.array(probs)), expected, rtol=1e-12)
