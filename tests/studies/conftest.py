"""Fixtures of the studies' tests: the default mine, and the joint back-analysis's model, priors and
prediction grid (one per package: the grid is 7425 model runs)."""

from __future__ import annotations

import pytest

from cavefrag.comminution import psd
from cavefrag.config import validate_config
from cavefrag.core.schema import load_schema
from cavefrag.studies.joint_predictions import PredictionGrid
from cavefrag.studies.uncertainty.inputs import UncertainInput, resolve_inputs
from cavefrag.studies.uncertainty.sampled_model import SampledModel
from tests.studies.mines import TRUE_XI, broad_elements, default_mine


@pytest.fixture(scope="module")
def base() -> dict:
    """The default mine's config as written (not validated)."""
    return default_mine()


@pytest.fixture(scope="package")
def joint_cfg() -> dict:
    """The default mine's config, validated."""
    return validate_config(default_mine())


@pytest.fixture(scope="package")
def joint_model(joint_cfg) -> SampledModel:
    """400 elements loaded hard enough in shear that ξ shows in the drawpoint PSD."""
    elements = broad_elements(joint_cfg["cave"]["air_gap_m"], 400, seed=2, stress_factor=20.0)
    grid = psd.grid_from_config(joint_cfg["size_classes"])
    return SampledModel.build(grid, joint_cfg, TRUE_XI, elements, element_bins=32)


@pytest.fixture(scope="package")
def joint_priors(joint_cfg) -> dict[str, UncertainInput]:
    """The default mine's uncertain inputs by key (their priors)."""
    return {item.key: item for item in resolve_inputs(joint_cfg, load_schema())}


@pytest.fixture(scope="package")
def prediction_grid(joint_model, joint_priors) -> PredictionGrid:
    """The model on ξ in [1e-4, 1] × the primary x50 × the Hardin strength."""
    return PredictionGrid.build(
        joint_model, (1e-4, 1.0), [joint_priors["primary_psd.x50_m"], joint_priors["ore.hardin.strength_pa"]]
    )
