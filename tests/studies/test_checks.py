"""The studies' config checks: the uncertainty section's sample count and what ξ from the
back-analysis needs."""

from __future__ import annotations

from tests.studies.mines import refused, with_inputs


def test_samples_must_be_a_power_of_two(base):
    cfg = with_inputs(
        base, {"ore.a_pct": {"distribution": "uniform", "low": 55.0, "high": 70.0}}, samples=100
    )
    refused(cfg, "uncertainty.samples", "100", "power of 2")


def test_backanalysis_xi_needs_measured_sieving(base):
    cfg = with_inputs(base, {"cave.shear_efficiency_xi": {"distribution": "from_backanalysis"}})
    cfg["measured"] = {}
    refused(cfg, "from_backanalysis", "measured")
