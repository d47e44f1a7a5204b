"""Compaction steadiness and the shear clock, on hand-made rows (no LIGGGHTS needed)."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.shear_cell.runs import compaction_state, is_steady

TARGET = 24.8e3


def rows(sigma, gap, every=50, end=14000):
    """``fix ave/time`` rows (step, σ_N, τ, gap, v_z) ending at ``end``."""
    steps = np.arange(end - every * (len(sigma) - 1), end + 1, every)
    return np.column_stack([steps, sigma, np.zeros_like(sigma), gap, np.zeros_like(sigma)])


def test_a_plate_at_rest_on_target_is_steady():
    state = compaction_state(rows(np.full(60, TARGET), np.full(60, 5e-3)), TARGET, window_steps=1500)
    assert state["sigma_error"] == 0.0 and state["gap_drift"] == 0.0
    assert state["window_steps"] == 1500
    assert is_steady(state, 0.01)


def test_a_plate_still_arriving_is_not_steady():
    """As the K_n = 3000 N/m CI cell ended its fixed compaction: σ_N 3–4 kPa, gap still closing."""
    n = 60
    arriving = rows(np.linspace(2e3, 4e3, n), np.linspace(6.2e-3, 5.9e-3, n))
    state = compaction_state(arriving, TARGET, window_steps=1500)
    assert state["sigma_error"] > 0.8 and state["gap_drift"] > 0.01
    assert not is_steady(state, 0.01)


@pytest.mark.parametrize(
    ("sigma_off", "drift", "steady"), [(0.005, 0.0, True), (0.02, 0.0, False), (0.0, 0.03, False)]
)
def test_both_the_load_and_the_gap_must_hold(sigma_off, drift, steady):
    n = 30
    gap = 5e-3 * (1.0 - drift * (np.arange(n) >= n // 2))
    state = compaction_state(rows(np.full(n, TARGET * (1 + sigma_off)), gap), TARGET, window_steps=1500)
    assert is_steady(state, 0.01) is steady
