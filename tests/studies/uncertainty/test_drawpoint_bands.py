"""Per-drawpoint bands of the forecast: with one drawpoint they are the sector's own bands of the
drawpoint stage (the same samples through the same model, grouped the other way), and a group that
drew nothing has no row."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.config import validate_config
from cavefrag.core.schema import load_schema
from cavefrag.studies.uncertainty.drawpoint_bands import BAND_STATISTICS, PERCENTILES, drawpoint_bands
from cavefrag.studies.uncertainty.inputs import resolve_inputs
from cavefrag.studies.uncertainty.propagation import STATISTICS, propagate
from cavefrag.studies.uncertainty.sampled_model import SampledModel
from cavefrag.studies.uncertainty.sampling import correlation_matrix, sample_inputs
from tests.studies.mines import WINDOWS, broad_elements, default_mine

INPUTS = {
    "cave.shear_efficiency_xi": {"distribution": "lognormal", "log_sd": 0.5},
    "ore.hardin.strength_pa": {"distribution": "lognormal", "log_sd": 0.5},
    "primary_psd.x50_m": {"distribution": "lognormal", "log_sd": 0.15},
}


def study(drawpoint_of, bins=8, samples=16):
    cfg = copy.deepcopy(default_mine())
    cfg["uncertainty"] = {"inputs": INPUTS, "samples": samples}
    cfg = validate_config(cfg)
    grid = psd.grid_from_config(cfg["size_classes"])
    elements = broad_elements(cfg["cave"]["air_gap_m"], 300, seed=7)
    elements = dataclasses.replace(elements, drawpoint=drawpoint_of(elements))
    items = resolve_inputs(cfg, load_schema())
    drawn = sample_inputs(items, correlation_matrix(cfg, items), samples, cfg["uncertainty"]["seed"])
    model = SampledModel.build(grid, cfg, cfg["cave"]["shear_efficiency_xi"], elements, bins)
    return cfg, model, drawn


def test_one_drawpoints_bands_are_the_sectors_bands_of_the_drawpoint_stage():
    cfg, model, drawn = study(lambda e: np.zeros(e.window.size, dtype=np.int64))
    bands = drawpoint_bands(model, drawn, cfg["cave"]["oversize_m"], 8)
    sector = propagate(model, drawn, cfg["cave"]["oversize_m"])
    stage = sector.stage_names.index("drawpoint")
    assert bands["period"].tolist() == list(WINDOWS) and set(bands["drawpoint"]) == {"DP01"}
    for name in BAND_STATISTICS:
        values = sector.statistics[drawn.band_rows, :, stage, STATISTICS.index(name)]
        expected = np.percentile(values, PERCENTILES, axis=0)  # (2, windows)
        for i, q in enumerate(PERCENTILES):
            np.testing.assert_allclose(bands[f"{name}_p{q:02.0f}"], expected[i], rtol=1e-12)
    assert (bands["p80_m_p05"] < bands["p80_m_p95"]).all()


def test_groups_that_drew_nothing_have_no_row_and_the_rest_keep_period_then_drawpoint_order():
    def split(elements):  # DP02 draws only in the second window, DP03 never
        return np.where((elements.window == 1) & (np.arange(elements.window.size) % 2 == 0), 1, 0)

    cfg, model, drawn = study(split, samples=8)
    bands = drawpoint_bands(model, drawn, cfg["cave"]["oversize_m"], 8)
    assert list(zip(bands["period"], bands["drawpoint"], strict=True)) == [
        (WINDOWS[0], "DP01"),
        (WINDOWS[1], "DP01"),
        (WINDOWS[1], "DP02"),
    ]
    assert bands["drawpoint_index"].tolist() == [0, 0, 1]
    assert np.isfinite(bands.drop(columns=["drawpoint", "period"]).to_numpy(float)).all()


def test_bands_need_the_dems_drawpoints():
    cfg, model, drawn = study(lambda e: None)
    with pytest.raises(ValueError, match="need the DEM's drawn elements"):
        drawpoint_bands(model, drawn, cfg["cave"]["oversize_m"], 8)
