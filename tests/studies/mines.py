"""Shared helpers of the studies' tests: the default mine's config, that config with its uncertain
inputs replaced, a config that validation refuses, a back-analysis result, and drawn elements of a
broad loading."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from cavefrag.comminution.compression import void_ratio_from_porosity
from cavefrag.config import ConfigError, validate_config
from cavefrag.hybrid.products import ElementLoading
from cavefrag.studies.uncertainty.element_pairs import DrawnElements

REPO = Path(__file__).resolve().parents[2]
WINDOWS = ("00-06mo", "06-12mo")
TRUE_XI = 0.05
"""ξ of the joint back-analysis tests' model and of their synthetic sievings."""
BACKANALYSIS = {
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
"""An ``xi_backanalysis.json`` of ξ fitted with the primary x50 (five ξ nodes, four x50 nodes)."""


def default_mine() -> dict:
    """The default mine's config as written (``config/config.yaml``, not validated)."""
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def with_inputs(base: dict, inputs: dict, correlations: list | None = None, **section) -> dict:
    """A copy of ``base`` whose ``uncertainty`` section is ``inputs`` (and ``correlations``, ``section``)."""
    cfg = copy.deepcopy(base)
    cfg["uncertainty"] = {"inputs": inputs, **section}
    if correlations is not None:
        cfg["uncertainty"]["correlations"] = correlations
    return cfg


def refused(cfg: dict, *fragments: str) -> str:
    """The message of the :class:`ConfigError` that validation raises for ``cfg``, checked to hold
    every one of ``fragments``."""
    with pytest.raises(ConfigError) as caught:
        validate_config(cfg)
    message = str(caught.value)
    for fragment in fragments:
        assert fragment in message, message
    return message


def broad_elements(air_gap_m: float, count: int, seed: int, stress_factor: float = 1.0) -> DrawnElements:
    """``count`` drawn elements of a broad loading (normal stress times ``stress_factor``) falling the
    air gap, with random masses, in the two :data:`WINDOWS`."""
    rng = np.random.default_rng(seed)
    spread = ElementLoading.random_spread(count, rng)
    loading = ElementLoading(
        fall_height_m=np.full(count, air_gap_m),
        normal_stress_pa=spread.normal_stress_pa * stress_factor,
        shear_strain=spread.shear_strain,
        octahedral_stress_pa=spread.octahedral_stress_pa,
        void_ratio=np.full(count, void_ratio_from_porosity(0.35)),
    )
    return DrawnElements(loading, rng.uniform(5e3, 2e4, count), rng.integers(0, 2, count), WINDOWS)
