"""Comminution energies (paper eqs. 5 and 6) and the one place for energy unit conversions.

SI inside: energy densities in J/m³ (= Pa), specific energies in J/kg. kWh/t appears only at the
edge, for the JK breakage parameters (docs/design.md §8).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.core.constants import STANDARD_GRAVITY_M_S2

J_PER_KG_PER_KWH_PER_T = 3600.0  # 1 kWh/t = 3.6e6 J / 1000 kg


def kwh_per_t_from_j_per_kg(specific_energy_j_per_kg: ArrayLike) -> NDArray[np.float64]:
    """Convert a specific energy from J/kg to kWh/t."""
    return np.asarray(specific_energy_j_per_kg, dtype=float) / J_PER_KG_PER_KWH_PER_T


def j_per_kg_from_kwh_per_t(specific_energy_kwh_per_t: ArrayLike) -> NDArray[np.float64]:
    """Convert a specific energy from kWh/t to J/kg."""
    return np.asarray(specific_energy_kwh_per_t, dtype=float) * J_PER_KG_PER_KWH_PER_T


def bulk_density(solid_density_kg_m3: ArrayLike, porosity: ArrayLike) -> NDArray[np.float64]:
    """Bulk density ρ_b = ρ_s·(1 − n) of a granular mass with porosity n (kg/m³)."""
    return np.asarray(solid_density_kg_m3, dtype=float) * (1.0 - np.asarray(porosity, dtype=float))


def impact_energy_density(rock_density_kg_m3: ArrayLike, drop_height_m: ArrayLike) -> NDArray[np.float64]:
    """Eq. (5): E = ρ g H, the kinetic energy per unit volume after a fall of H metres (J/m³)."""
    rho = np.asarray(rock_density_kg_m3, dtype=float)
    return rho * impact_specific_energy(drop_height_m)


def impact_specific_energy(drop_height_m: ArrayLike) -> NDArray[np.float64]:
    """Eq. (5) per unit mass: E = g H (J/kg)."""
    height = np.asarray(drop_height_m, dtype=float)
    if np.any(height < 0.0):
        raise ValueError(f"drop height must be ≥ 0 m, got {float(np.min(height))!r}")
    return STANDARD_GRAVITY_M_S2 * height


def shear_energy_density(
    xi: ArrayLike, normal_stress_pa: ArrayLike, shear_strain: ArrayLike
) -> NDArray[np.float64]:
    """Eq. (6): E = ξ σ Γ, the shear comminution energy per unit volume (J/m³).

    For a stress–strain path, pass arrays along the last axis of increments ΔΓ_k with their stresses
    σ_k and use :func:`shear_energy_density_path`.
    """
    return (
        np.asarray(xi, dtype=float)
        * np.asarray(normal_stress_pa, dtype=float)
        * np.asarray(shear_strain, dtype=float)
    )


def shear_energy_density_path(
    xi: ArrayLike, normal_stress_pa: ArrayLike, strain_increments: ArrayLike
) -> NDArray[np.float64]:
    """Eq. (6) accumulated along a path: E = ξ Σ_k σ_k ΔΓ_k (J/m³), path along the last axis."""
    sigma = np.asarray(normal_stress_pa, dtype=float)
    dgamma = np.asarray(strain_increments, dtype=float)
    return np.asarray(xi, dtype=float) * np.sum(sigma * dgamma, axis=-1)


def specific_from_density(energy_density_j_m3: ArrayLike, density_kg_m3: ArrayLike) -> NDArray[np.float64]:
    """Energy per unit mass (J/kg) from energy per unit volume (J/m³) and the density it refers to.

    Shear energy (6) is per unit volume of the granular mass, so divide by the *bulk* density.
    """
    rho = np.asarray(density_kg_m3, dtype=float)
    if np.any(rho <= 0.0):
        raise ValueError(f"density must be > 0 kg/m³, got {float(np.min(rho))!r}")
    return np.asarray(energy_density_j_m3, dtype=float) / rho
