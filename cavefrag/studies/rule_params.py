"""What the sampled model of the uncertainty study and of the ξ back-analysis reads of a mine config:
the params of their workflow rules (:func:`cavefrag.studies.uncertainty.study.model_config` turns them
back into a config)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cavefrag.hybrid.checks import fit_with_keys
from cavefrag.hybrid.rule_params import DEM_CAVE_KEYS, MINE_KEYS


def model_params(config: Mapping[str, Any]) -> dict[str, Any]:
    """The params of the uncertainty rule: the hybrid stages' sections (``cave.nominal`` only for a
    nominal cave, the one that reads it), ``cave_extra`` and the sections of the circuit and the study."""
    dem = config["cave"]["loading"] == "dem"
    cave_keys = DEM_CAVE_KEYS if dem else (*DEM_CAVE_KEYS[:3], "nominal", *DEM_CAVE_KEYS[3:])
    return {
        "mine": {k: config["mine"][k] for k in MINE_KEYS},
        "ore": config["ore"],
        "cave": {k: config["cave"][k] for k in cave_keys},
        "cave_extra": {k: config["cave"][k] for k in ("loading", "oversize_m")},
        "primary_psd": config["primary_psd"],
        "size_classes": config["size_classes"],
        "circuit": config["circuit"],
        "uncertainty": config["uncertainty"],
    }


def backanalysis_params(config: Mapping[str, Any]) -> dict[str, Any]:
    """The :func:`model_params` of the ξ back-analysis: only the priors of the inputs it fits with ξ
    (editing another input's spread re-runs the uncertainty study, not the fit)."""
    uncertainty = config["uncertainty"]
    return {
        **model_params(config),
        "uncertainty": {
            "inputs": {k: uncertainty["inputs"][k] for k in fit_with_keys(config)},
            "element_bins": uncertainty["element_bins"],
            "correlations": [],
        },
    }
