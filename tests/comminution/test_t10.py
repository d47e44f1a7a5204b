"""JK t10 (eq. 2) and the Shi–Kojovic size effect (cavefrag.comminution.t10)."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution.energy import J_PER_KG_PER_KWH_PER_T
from cavefrag.comminution.t10 import t10_jk_pct, t10_shi_kojovic_pct


def test_t10_limits_zero_energy_and_saturation():
    assert t10_jk_pct(0.0, 62.0, 0.9) == 0.0
    assert t10_jk_pct(1e-9, 62.0, 0.9) == pytest.approx(62.0 * 0.9 * 1e-9 / 3600.0, rel=1e-6)
    assert t10_jk_pct(1e9, 62.0, 0.9) == pytest.approx(62.0, abs=1e-12)
    energies = np.linspace(0.0, 1e5, 50)
    assert np.all(np.diff(t10_jk_pct(energies, 62.0, 0.9)) > 0.0)


def test_t10_uses_kwh_per_t_for_b():
    # 1 kWh/t = 3600 J/kg; b·Ecs = 1 at Ecs = 1/b kWh/t
    b = 0.8
    assert t10_jk_pct(J_PER_KG_PER_KWH_PER_T / b, 50.0, b) == pytest.approx(50.0 * (1 - np.exp(-1.0)))


def test_shi_kojovic_reduces_to_jk_with_b_equal_fmat_x():
    f_mat, size = 0.02, 0.05  # kg/(J·m), m
    energies = np.array([10.0, 100.0, 1000.0])
    b_t_per_kwh = f_mat * size * J_PER_KG_PER_KWH_PER_T
    assert np.allclose(
        t10_shi_kojovic_pct(energies, size, 60.0, f_mat),
        t10_jk_pct(energies, 60.0, b_t_per_kwh),
        rtol=1e-12,
    )
    # bigger particles break more at the same specific energy, nothing below E_min
    t10_sizes = t10_shi_kojovic_pct(100.0, np.array([0.01, 0.1, 1.0]), 60.0, f_mat)
    assert np.all(np.diff(t10_sizes) > 0.0)
    assert t10_shi_kojovic_pct(50.0, 0.1, 60.0, f_mat, e_min_j_per_kg=60.0) == 0.0


@pytest.mark.parametrize("energy", [float("nan"), -1.0])
def test_a_nan_or_negative_specific_energy_is_refused_by_both_t10_laws(energy: float) -> None:
    """A NaN energy once came out as a NaN PSD (then a misleading 'loses mass'); Shi–Kojovic took a
    negative energy as 0."""
    with pytest.raises(ValueError, match="specific energy must be ≥ 0 J/kg"):
        t10_jk_pct([1.0, energy], 50.0, 1.0)
    with pytest.raises(ValueError, match="specific energy must be ≥ 0 J/kg"):
        t10_shi_kojovic_pct([1.0, energy], 0.1, 50.0, 0.01)
    assert np.isfinite(t10_jk_pct([np.inf], 50.0, 1.0)).all()
