"""Hybrid prediction (paper §4): each element's product = compression(shear(impact(primary PSD))).

Element loadings are arrays over material elements (SI): one per drawn element from the cave-sector
DEM (:mod:`cavefrag.hybrid.windows`), or the config's labelled *nominal* quick-look path.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.compression import HardinParameters, compression_breakage
from cavefrag.comminution.energy import (
    bulk_density,
    impact_specific_energy,
    shear_energy_density,
    specific_from_density,
)
from cavefrag.comminution.psd import SizeGrid

CAVE_STAGES = ("cave_impact", "cave_shear", "drawpoint")
"""Stage names of the cave, in order: after the air-gap fall, after IMZ shear, after compression."""


@dataclass(frozen=True)
class ElementLoading:
    """What each material element experiences on its way through the cave (arrays of equal shape).

    fall_height_m: free fall through the air gap (m), eq. (5).
    normal_stress_pa, shear_strain: σ and Γ of the shear path, eq. (6) (use the path-averaged σ).
    octahedral_stress_pa, void_ratio: Hardin (1985) compression loading in stagnant zones.
    """

    fall_height_m: NDArray[np.float64]
    normal_stress_pa: NDArray[np.float64]
    shear_strain: NDArray[np.float64]
    octahedral_stress_pa: NDArray[np.float64]
    void_ratio: NDArray[np.float64]

    @classmethod
    def uniform(cls, n_elements: int, **values: float) -> ElementLoading:
        """The same loading for ``n_elements`` elements (the nominal quick-look path)."""
        return cls(**{k: np.full(n_elements, float(v)) for k, v in values.items()})


@dataclass(frozen=True)
class CaveMaterial:
    """Material constants of the cave stage."""

    ore: OreBreakage
    hardin: HardinParameters
    shear_efficiency_xi: float
    bulk_density_kg_m3: float
    fractal_dimension: float = 2.5

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], xi: float | None = None) -> CaveMaterial:
        """From a validated config: ``ore`` (breakage, Hardin), ``mine`` (densities) and ξ (``xi``, or
        ``cave.shear_efficiency_xi`` when it is a number)."""
        mine, ore = cfg["mine"], cfg["ore"]
        if xi is None:
            xi = cfg["cave"]["shear_efficiency_xi"]
            if not isinstance(xi, int | float):
                raise ValueError(f"cave.shear_efficiency_xi = {xi!r}: pass the shear-cell ξ_B as xi=")
        return cls(
            ore=OreBreakage.from_config(ore),
            hardin=HardinParameters.from_config(ore["hardin"]),
            shear_efficiency_xi=float(xi),
            bulk_density_kg_m3=float(bulk_density(mine["rock_density_kg_m3"], mine["bulk_porosity"])),
            fractal_dimension=ore["hardin"]["fractal_dimension"],
        )


def nominal_loading(cave: Mapping[str, Any]) -> ElementLoading:
    """Quick look (``cave.loading: nominal``): one element loaded by the ``cave.nominal`` path."""
    nominal = cave["nominal"]
    return ElementLoading.uniform(
        1,
        fall_height_m=cave["air_gap_m"],
        normal_stress_pa=nominal["normal_stress_pa"],
        shear_strain=nominal["shear_strain"],
        octahedral_stress_pa=nominal["octahedral_stress_pa"],
        void_ratio=nominal["void_ratio"],
    )


def specific_energies(
    loading: ElementLoading, material: CaveMaterial
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Impact g·H (eq. 5) and shear ξσΓ/ρ_bulk (eq. 6) specific energies per element (J/kg)."""
    impact = impact_specific_energy(loading.fall_height_m)
    shear = specific_from_density(
        shear_energy_density(material.shear_efficiency_xi, loading.normal_stress_pa, loading.shear_strain),
        material.bulk_density_kg_m3,
    )
    return impact, shear


def cave_products(
    grid: SizeGrid, primary: ArrayLike, loading: ElementLoading, material: CaveMaterial
) -> dict[str, NDArray[np.float64]]:
    """Per-element PSDs after each cave stage; keys are :data:`CAVE_STAGES`, arrays (elements, n).

    Impact: E = g H (eq. 5 per mass). Shear: E = ξ σ Γ / ρ_bulk (eq. 6 per mass). Both break once
    with the JK t10 model under the ore's low-energy appearance convention (``ore.appearance``,
    default ``no_t1_knot``); compression shifts toward the fractal grading by Hardin's B_r.
    """
    n_elements = np.shape(loading.fall_height_m)[0]
    feed = np.broadcast_to(np.asarray(primary, dtype=float), (n_elements, grid.n))
    impact_energy, shear_energy = specific_energies(loading, material)
    convention = material.ore.appearance.low_energy
    impact = _unbroken_where_no_energy(
        impact_energy, feed, impact_breakage(grid, feed, impact_energy, material.ore, convention=convention)
    )
    shear = _unbroken_where_no_energy(
        shear_energy, impact, impact_breakage(grid, impact, shear_energy, material.ore, convention=convention)
    )
    compressed = compression_breakage(
        grid,
        shear,
        loading.octahedral_stress_pa,
        loading.void_ratio,
        material.hardin,
        material.fractal_dimension,
    )
    return dict(zip(CAVE_STAGES, (impact, shear, compressed), strict=True))


def _unbroken_where_no_energy(
    energy: NDArray[np.float64], feed: NDArray[np.float64], product: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The feed itself (bit for bit) for elements that received no energy (no air gap, no shear)."""
    return np.where(np.asarray(energy)[:, None] == 0.0, feed, product)


def mass_weighted_mean(retained: ArrayLike, masses_kg: ArrayLike) -> NDArray[np.float64]:
    """Blend element PSDs (elements, n) weighted by element mass: the drawpoint PSD of a window."""
    weights = np.asarray(masses_kg, dtype=float)
    if weights.ndim != 1 or np.any(weights < 0.0) or weights.sum() <= 0.0:
        raise ValueError("element masses must be a 1-D array of non-negative values with a positive sum")
    return np.einsum("e,ei->i", weights / weights.sum(), np.asarray(retained, dtype=float))
