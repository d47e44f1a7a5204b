"""Comminution convergence study: sieve ratio and energy bins against their references."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from cavefrag.comminution.psd import SQRT2
from cavefrag.hybrid.products import CaveMaterial, ElementLoading
from cavefrag.studies.comminution_study import COLUMNS, ERRORS, comminution_study

SIZE_CLASSES = {"top_m": 5.0, "bottom_m": 1.0e-4, "ratio": SQRT2}
PRIMARY = {"model": "rosin_rammler", "x50_m": 0.6, "n": 1.1}
N_WINDOWS = 2


@pytest.fixture
def material(cave_material: CaveMaterial) -> CaveMaterial:
    return cave_material


@pytest.fixture
def draw() -> tuple[ElementLoading, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(8)
    n = 1500
    loading = ElementLoading.random_spread(n, rng)
    return loading, rng.uniform(0.5, 1.5, n), rng.integers(0, N_WINDOWS, n)


def run(draw, material, knob_values, **kwargs) -> pd.DataFrame:
    loading, masses, groups = draw
    return comminution_study(
        loading, masses, groups, N_WINDOWS, SIZE_CLASSES, PRIMARY, material, knob_values, **kwargs
    )


def test_one_row_per_setting_with_the_study_columns(draw, material):
    ticks = itertools.count()
    table = run(
        draw,
        material,
        {"size_ratio": [2.0, 2.0**0.25], "energy_bins": [4, 32]},
        clock=lambda: float(next(ticks)),
    )
    assert tuple(table.columns) == COLUMNS
    assert (table["study"] == "comminution").all()
    ratio = table[table["knob"] == "size_ratio"].set_index("value")
    np.testing.assert_allclose(ratio.index, [2.0**0.25, SQRT2, 2.0])  # the config's √2 is added
    assert ratio["is_default"].tolist() == [False, True, False]
    assert ratio["is_reference"].tolist() == [True, False, False]
    bins = table[table["knob"] == "energy_bins"]
    assert bins["value"].tolist() == [0.0, 4.0, 32.0]  # 0: one product per element, always run
    assert bins["is_default"].tolist() == [True, False, False]
    assert bins["is_reference"].tolist() == [True, False, False]
    np.testing.assert_array_equal(table["wall_time_s"], 1.0)  # each setting's time is its own clock span


def test_reference_rows_have_zero_error_and_no_error_is_negative(draw, material):
    table = run(draw, material, {"size_ratio": [2.0, 2.0**0.25], "energy_bins": [1, 8]})
    errors = table[list(ERRORS)].to_numpy()
    assert np.all(np.isfinite(errors)) and np.all(errors >= 0.0)
    assert np.all(table.loc[table["is_reference"], list(ERRORS)].to_numpy() == 0.0)
    assert np.all(table.loc[~table["is_reference"], "passing_error_pp"] > 0.0)


def test_a_coarser_grid_errs_more_than_a_finer_one(draw, material):
    table = run(draw, material, {"size_ratio": [2.0, SQRT2, 2.0**0.25]}).set_index("value")
    assert set(table["knob"]) == {"size_ratio"}
    assert table.loc[2.0, "passing_error_pp"] > table.loc[SQRT2, "passing_error_pp"] > 0.0
    assert table.loc[2.0, "p50_error"] > table.loc[SQRT2, "p50_error"]


def test_more_energy_bins_err_less(draw, material):
    table = run(draw, material, {"energy_bins": [1, 64]}).set_index("value")
    assert table.loc[64.0, "passing_error_pp"] < table.loc[1.0, "passing_error_pp"]
    assert table.loc[64.0, "passing_error_pp"] < 0.1  # well inside the 2 pp budget


def test_unknown_knobs_and_bad_values_are_refused(draw, material):
    with pytest.raises(
        ValueError, match=r"unknown comminution knob\(s\) \['particles'\].*size_ratio, energy_bins"
    ):
        run(draw, material, {"size_ratio": [2.0], "particles": [100]})
    with pytest.raises(ValueError, match=r"size_ratio = 1.0 must be a number > 1"):
        run(draw, material, {"size_ratio": [1.0]})
    with pytest.raises(ValueError, match=r"energy_bins = 2.5 must be a whole number"):
        run(draw, material, {"energy_bins": [2.5]})
