"""The drawn elements every sample shares (loading, mass, reporting window) and their (window, bin)
pairs, each loaded once per sample (:func:`pair_loading`).

Element bins (``uncertainty.element_bins``): the elements are grouped once into bins of similar
impact and shear loading (:func:`cavefrag.hybrid.products.loading_bins`, at the config's nominal
material); every (window, bin) pair shares one impact and one shear product per sample, at the pair's
mass-weighted mean fall height and shear work (exact for a sample's ξ, ρ_bulk and air gap, which
scale every element alike). Compression is linear in its weight w, so each element's own w (its
Hardin B_r on the pair's shear product) is averaged, as in
:func:`cavefrag.hybrid.windows.window_products`. ``None``: every element is its own pair, and a sample
at the config's values reproduces the deterministic workflow to round-off.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cavefrag.comminution.energy import shear_energy_density
from cavefrag.hybrid.products import CaveMaterial, ElementEnergies, ElementLoading, loading_bins
from cavefrag.hybrid.windows import LoadingPairs


@dataclass(frozen=True)
class DrawnElements:
    """What the samples share: every drawn element's loading, mass and reporting window."""

    loading: ElementLoading
    masses_kg: NDArray[np.float64]
    window: NDArray[np.int64]
    window_labels: tuple[str, ...]
    drawpoint: NDArray[np.int64] | None = None  # each element's drawpoint (None: the nominal path)

    @classmethod
    def nominal(cls, loading: ElementLoading, window_labels: Sequence[str]) -> DrawnElements:
        """The nominal quick look: the one nominal path in every window (unit mass each)."""
        n = len(window_labels)
        repeated = ElementLoading(**{k: np.repeat(v, n) for k, v in loading.__dict__.items()})
        return cls(repeated, np.ones(n), np.arange(n), tuple(window_labels))


@dataclass(frozen=True)
class PairLoading:
    """The elements' (window, bin) pairs, fixed for every sample, and what each pair is loaded by:
    its mass-weighted mean fall height (m) and ∫σdΓ (eq. 6 at ξ = 1, J/m³), clipped into the pair's
    range so equal loadings give that loading exactly, and its share ``weight`` of its window's mass."""

    pairs: LoadingPairs
    fall_height_m: NDArray[np.float64]
    shear_work_pa: NDArray[np.float64]
    weight: NDArray[np.float64]

    @property
    def count(self) -> int:
        return self.pairs.count


def pair_loading(elements: DrawnElements, material: CaveMaterial, element_bins: int | None) -> PairLoading:
    """Group the elements into (window, bin) pairs by their loading at ``material`` (``None``: one
    pair per element) and load each pair."""
    loading, masses = elements.loading, elements.masses_kg
    n_windows = len(elements.window_labels)
    window_mass = np.bincount(elements.window, weights=masses, minlength=n_windows)
    if np.any(window_mass <= 0.0):
        empty = [elements.window_labels[k] for k in np.flatnonzero(window_mass <= 0.0)]
        raise ValueError(f"no drawn mass in the reporting windows {empty}")
    bins = None
    if element_bins is not None:
        energies = ElementEnergies.of(loading, material)
        bins = loading_bins(energies.coordinates(material.ore), masses, element_bins)
    pairs = LoadingPairs.of(elements.window, bins, masses)
    work = shear_energy_density(1.0, loading.normal_stress_pa, loading.shear_strain)
    return PairLoading(
        pairs,
        pairs.mean(loading.fall_height_m),
        pairs.mean(work),
        pairs.mass_kg / window_mass[pairs.group],
    )


__all__ = [
    "DrawnElements",
    "PairLoading",
    "pair_loading",
]
