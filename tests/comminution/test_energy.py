"""Comminution energies (eqs. 5 and 6) and unit conversions."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import energy


def test_kwh_per_t_round_trip():
    assert energy.kwh_per_t_from_j_per_kg(3600.0) == pytest.approx(1.0)
    values = np.array([0.0, 1.0, 123.4])
    assert np.allclose(energy.j_per_kg_from_kwh_per_t(energy.kwh_per_t_from_j_per_kg(values)), values)


def test_impact_energy_is_rho_g_h_and_g_h_per_mass():
    # eq. (5): a 30 m fall of 2700 kg/m³ rock
    assert energy.impact_energy_density(2700.0, 30.0) == pytest.approx(2700.0 * 9.80665 * 30.0)
    assert energy.impact_specific_energy(30.0) == pytest.approx(9.80665 * 30.0)
    with pytest.raises(ValueError, match="drop height must be ≥ 0"):
        energy.impact_specific_energy(-1.0)


def test_shear_energy_path_equals_constant_stress_product():
    # eq. (6) accumulated along a path equals ξσΓ for constant σ
    dgamma = np.full(100, 0.05)
    sigma = np.full(100, 2.0e5)
    assert energy.shear_energy_density_path(0.05, sigma, dgamma) == pytest.approx(
        energy.shear_energy_density(0.05, 2.0e5, 5.0)
    )
    assert energy.shear_energy_density(0.05, 2.0e5, 5.0) == pytest.approx(5.0e4)


def test_shear_per_mass_uses_bulk_density():
    rho_b = energy.bulk_density(2700.0, 0.35)
    assert rho_b == pytest.approx(1755.0)
    assert energy.specific_from_density(1755.0, rho_b) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="density must be > 0"):
        energy.specific_from_density(1.0, 0.0)
