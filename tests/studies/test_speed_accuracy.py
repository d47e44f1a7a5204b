"""Pareto front, PSD errors, budgets and the chosen defaults of the speed-against-accuracy tables."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cavefrag.comminution import psd
from cavefrag.studies.speed_accuracy import (
    annotate,
    budget_ratio,
    defaults_table,
    pareto_front,
    psd_errors,
    relative_error,
    speed_accuracy_chart,
)

BUDGET = {"omega_hat": 0.02, "passing_pp": 2.0, "p50_p80": 0.05}


def pareto_by_sweep(cost: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Independent reference: sweep the costs upwards; a point survives when it has the least error
    of its cost and beats every strictly cheaper point."""
    keep = np.zeros(cost.size, bool)
    best_before = np.inf
    for c in np.unique(cost):
        group = cost == c
        least = error[group].min()
        keep[group] = (error[group] == least) & (least < best_before)
        best_before = min(best_before, least)
    return keep


@pytest.mark.parametrize("seed", range(20))
def test_pareto_front_matches_a_sweep(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cost = rng.integers(1, 8, 30).astype(float)  # ties on purpose
    error = rng.integers(1, 8, 30).astype(float)
    assert np.array_equal(pareto_front(cost, error), pareto_by_sweep(cost, error))


def test_pareto_front_of_a_tradeoff_keeps_all_and_drops_dominated() -> None:
    cost = np.array([1.0, 2.0, 4.0, 3.0])
    error = np.array([1.0, 0.5, 0.1, 0.6])  # the last is beaten by (2, 0.5)
    assert pareto_front(cost, error).tolist() == [True, True, True, False]


def test_relative_error_of_zero_reference_is_nan() -> None:
    assert np.isnan(relative_error([1.0], 0.0)).all()
    assert relative_error([1.1, 0.9], 1.0) == pytest.approx([0.1, 0.1])


def test_psd_errors_of_a_psd_shifted_one_class_is_the_sieve_ratio() -> None:
    """A PSD moved one √2 class coarser on the same grid has P50 and P80 exactly √2 larger (closed form)."""
    grid = psd.sieve_series(4.0, 1e-4)
    ref = psd.rosin_rammler(grid, 0.05, 0.9)
    ref[0] = 0.0  # room at the top for the shift
    ref /= ref.sum()
    shifted = np.append(ref[1:], 0.0)
    errors = psd_errors(grid, shifted, grid, ref)
    assert errors["p50_error"] == pytest.approx(np.sqrt(2.0) - 1.0, rel=1e-9)
    assert errors["p80_error"] == pytest.approx(np.sqrt(2.0) - 1.0, rel=1e-9)
    assert psd_errors(grid, ref, grid, ref) == pytest.approx({k: 0.0 for k in errors}, abs=1e-12)


def test_psd_errors_across_grids_are_zero_on_shared_sieves_only() -> None:
    """Merging pairs of √2 classes gives a ratio-2 grid with the same passing at every second sieve;
    in between, log interpolation of a curved passing curve misses by a measurable amount."""
    fine = psd.sieve_series(4.0, 1e-4 / np.sqrt(2.0) ** 0)
    ref = psd.rosin_rammler(fine, 0.05, 0.9)
    n = fine.n - fine.n % 2
    coarse = psd.SizeGrid(fine.upper_m[:n:2])
    merged = ref[:n].reshape(-1, 2).sum(axis=1)
    merged[-1] += ref[n:].sum()
    shared = np.array([psd.passing_at(coarse, merged, s) for s in fine.upper_m[: n - 1 : 2]])
    assert np.allclose(shared, psd.passing(ref)[: n - 1 : 2], atol=1e-12)
    errors = psd_errors(coarse, merged, fine, ref)
    assert 0.05 < errors["passing_error_pp"] < 5.0


def table() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "knob": ["a"] * 4 + ["b"] * 2,
            "value": [1.0, 2.0, 3.0, 4.0, 10.0, 20.0],
            "is_default": [False, True, False, False, True, False],
            "is_reference": [False, False, False, True, False, True],
            "wall_time_s": [1.0, 2.0, 3.0, 4.0, 5.0, 9.0],
            "omega_hat_error": [0.05, 0.015, 0.001, 0.0, 0.03, np.nan],
        }
    )


def test_annotate_chooses_the_cheapest_within_budget_per_knob() -> None:
    out = annotate(table(), "shear_cell", BUDGET)
    assert out["budget_ratio"].tolist() == pytest.approx([2.5, 0.75, 0.05, 0.0, 1.5, 0.0])
    assert out.loc[out.chosen, "value"].tolist() == [2.0, 20.0]
    assert out["pareto"].tolist() == [True, True, True, True, True, True]
    defaults = defaults_table({"shear_cell": out}, {"shear_cell": {"a": "A (-)"}})
    assert defaults[["knob", "default", "cheapest_within_budget", "reference"]].values.tolist() == [
        ["a", 2.0, 2.0, 4.0],
        ["b", 10.0, 20.0, 20.0],
    ]
    assert defaults.loc[1, "default_budget_ratio"] == pytest.approx(1.5)


def test_budget_ratio_is_the_worst_budgeted_error() -> None:
    rows = pd.DataFrame({"p50_error": [0.01, 0.1], "p80_error": [0.04, 0.0], "passing_error_pp": [3.0, 1.0]})
    assert budget_ratio(rows, "cave", BUDGET).tolist() == pytest.approx([1.5, 2.0])


def test_chart_is_drawn(tmp_path) -> None:
    path = tmp_path / "chart.png"
    speed_accuracy_chart(annotate(table(), "shear_cell", BUDGET), {"a": "A (-)"}, "title", path)
    import matplotlib.image

    image = matplotlib.image.imread(path)
    assert image.shape[1] > 800 and image[..., :3].std() > 0.05  # a drawn figure, not a blank page


def test_a_default_within_budget_is_kept_against_a_setting_cheaper_only_by_timing_scatter() -> None:
    rows = table()
    rows.loc[rows.knob == "a", "wall_time_s"] = [1.95, 2.0, 3.0, 4.0]  # 2.5 % cheaper than the default
    rows.loc[0, "omega_hat_error"] = 0.01  # now within budget too
    chosen = annotate(rows, "shear_cell", BUDGET)
    assert chosen.loc[chosen.chosen & (chosen.knob == "a"), "value"].tolist() == [2.0]  # the default stays
    rows.loc[0, "wall_time_s"] = 1.0  # half the cost: worth the change
    chosen = annotate(rows, "shear_cell", BUDGET)
    assert chosen.loc[chosen.chosen & (chosen.knob == "a"), "value"].tolist() == [1.0]
