"""What the joint back-analysis needs from the model: the cave stages are the full run's first stages,
the nuisance nodes are prior quantiles, and the prediction grid is the model at every node."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.studies.joint_backanalysis import trapezoid_log_weights
from cavefrag.studies.joint_predictions import DRAWPOINT, MODEL_SCORES, nuisance_values
from cavefrag.studies.uncertainty.input_keys import XI_KEY


def test_cave_stages_are_the_first_stages_of_the_full_run(joint_model):
    values = {XI_KEY: np.array([0.02, 0.1]), "primary_psd.x50_m": np.array([0.5, 0.7])}
    assert np.array_equal(joint_model.cave_stages(values), joint_model.run(values)[:, :, : DRAWPOINT + 1])


def test_nuisance_nodes_are_prior_quantiles_with_normal_weights(joint_priors):
    values = nuisance_values(joint_priors["primary_psd.x50_m"], MODEL_SCORES)
    # lognormal(median 0.6, log_sd 0.15): node z is 0.6·exp(0.15 z)
    assert np.allclose(values, 0.6 * np.exp(0.15 * MODEL_SCORES), rtol=1e-9)
    weights = np.exp(trapezoid_log_weights(MODEL_SCORES.size, np.exp(-0.5 * MODEL_SCORES**2)))
    assert weights.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.argmax(weights) == MODEL_SCORES.size // 2


def test_the_prediction_grid_is_the_model_at_every_node(joint_model, prediction_grid):
    xi, x50, strength = prediction_grid.log_xi[20], prediction_grid.nuisances[0], prediction_grid.nuisances[1]
    values = {XI_KEY: np.exp([xi]), x50.key: nuisance_values(x50, MODEL_SCORES[[3]]),
              strength.key: nuisance_values(strength, MODEL_SCORES[[11]])}  # fmt: skip
    one = psd.passing(joint_model.cave_stages(values)[0, :, DRAWPOINT])
    assert np.allclose(prediction_grid.passing[20, 3, 11], one, atol=1e-14)
