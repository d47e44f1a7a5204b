"""Hybrid prediction (paper §4): each element's product = compression(shear(impact(primary PSD))).

Element loadings are arrays over material elements (SI): one per drawn element from the cave-sector
DEM (:mod:`cavefrag.hybrid.windows`), or the config's labelled *nominal* quick-look path.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.compression import HardinParameters, fractal_shift, predicted_relative_breakage
from cavefrag.comminution.energy import (
    J_PER_KG_PER_KWH_PER_T,
    bulk_density,
    impact_specific_energy,
    shear_energy_density,
    specific_from_density,
)
from cavefrag.comminution.psd import SizeGrid
from cavefrag.core.stages import CAVE_STAGES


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

    @classmethod
    def random_spread(cls, n_elements: int, rng: np.random.Generator) -> ElementLoading:
        """A broad random loading for benchmarks and tests: fall heights U(0, 40) m, σ lognormal about
        1 MPa, Γ U(0, 8), σ_oct lognormal about 4 MPa, e U(0.4, 0.8)."""
        return cls(
            fall_height_m=rng.uniform(0.0, 40.0, n_elements),
            normal_stress_pa=rng.lognormal(np.log(1.0e6), 0.5, n_elements),
            shear_strain=rng.uniform(0.0, 8.0, n_elements),
            octahedral_stress_pa=rng.lognormal(np.log(4.0e6), 0.7, n_elements),
            void_ratio=rng.uniform(0.4, 0.8, n_elements),
        )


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


@dataclass(frozen=True)
class ElementEnergies:
    """What the loading does to each element (1-D arrays of equal length): impact g·H (eq. 5) and shear
    ξσΓ/ρ_bulk (eq. 6) specific energies (J/kg), Hardin's (1985) predicted B_r (–)."""

    impact_j_per_kg: NDArray[np.float64]
    shear_j_per_kg: NDArray[np.float64]
    relative_breakage: NDArray[np.float64]

    def __post_init__(self) -> None:
        fields = {"impact": self.impact_j_per_kg, "shear": self.shear_j_per_kg, "B_r": self.relative_breakage}
        arrays = {name: np.asarray(value, dtype=float) for name, value in fields.items()}
        if any(a.ndim != 1 or a.shape != arrays["impact"].shape for a in arrays.values()):
            raise ValueError(
                f"element energies must be 1-D of one length, got {[a.shape for a in arrays.values()]}"
            )
        for name in ("impact", "shear"):
            if np.any(arrays[name] < 0.0):
                raise ValueError(
                    f"{name} specific energy must be ≥ 0 J/kg, got {float(np.min(arrays[name]))!r}"
                )

    @classmethod
    def of(cls, loading: ElementLoading, material: CaveMaterial) -> ElementEnergies:
        """Eqs. (5), (6) and Hardin's B_r of each element."""
        impact, shear = specific_energies(loading, material)
        b_r = predicted_relative_breakage(loading.octahedral_stress_pa, loading.void_ratio, material.hardin)
        return cls(np.asarray(impact, float), np.asarray(shear, float), np.asarray(b_r, float))

    def coordinates(self, ore: OreBreakage) -> NDArray[np.float64]:
        """(elements, 2) in [0, 1): 1 − exp(−b·E) of the impact and of the shear energy, i.e. t10/A of
        eq. (2) (b in t/kWh, E in kWh/t; with the Shi–Kojovic size effect, the ore's nominal b). The
        products follow t10 more evenly than E and saturate where it does, so :func:`loading_bins`
        splits these. B_r is not a coordinate: the binned blend averages the shift's weight per element
        exactly (:func:`cavefrag.hybrid.windows.window_products`)."""
        scale = ore.b_t_per_kwh / J_PER_KG_PER_KWH_PER_T  # kg/J
        return np.column_stack(
            [-np.expm1(-scale * self.impact_j_per_kg), -np.expm1(-scale * self.shear_j_per_kg)]
        )


def cave_products(
    grid: SizeGrid, primary: ArrayLike, loading: ElementLoading, material: CaveMaterial
) -> dict[str, NDArray[np.float64]]:
    """Per-element PSDs after each cave stage; keys are :data:`CAVE_STAGES`, arrays (elements, n).

    Impact: E = g H (eq. 5 per mass). Shear: E = ξ σ Γ / ρ_bulk (eq. 6 per mass). Both break once
    with the JK t10 model under the ore's low-energy appearance convention (``ore.appearance``,
    default ``no_t1_knot``); compression shifts toward the fractal grading by Hardin's B_r.
    """
    return products_from_energies(grid, primary, ElementEnergies.of(loading, material), material)


def products_from_energies(
    grid: SizeGrid, primary: ArrayLike, energies: ElementEnergies, material: CaveMaterial
) -> dict[str, NDArray[np.float64]]:
    """:func:`cave_products` from what the loading does to the rock (:class:`ElementEnergies`): the
    impact (eq. 5) and shear (eq. 6) specific energies and Hardin's (1985) B_r of each element.
    Returns ``{stage: (elements, n)}``.
    """
    impact, shear = broken_products(
        grid, primary, energies.impact_j_per_kg, energies.shear_j_per_kg, material
    )
    compressed = fractal_shift(grid, shear, energies.relative_breakage, material.fractal_dimension)[0]
    return dict(zip(CAVE_STAGES, (impact, shear, compressed), strict=True))


def broken_products(
    grid: SizeGrid,
    primary: ArrayLike,
    impact_j_per_kg: ArrayLike,
    shear_j_per_kg: ArrayLike,
    material: CaveMaterial,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """PSDs (elements, n) after the air-gap impact and after IMZ shear, each one JK breakage event
    (eq. 2) at the element's specific energy (J/kg, eqs. 5 and 6) under the ore's low-energy
    appearance convention."""
    impact_energy = np.asarray(impact_j_per_kg, dtype=float)
    shear_energy = np.asarray(shear_j_per_kg, dtype=float)
    feed = np.broadcast_to(np.asarray(primary, dtype=float), (impact_energy.shape[0], grid.n))
    convention = material.ore.appearance.low_energy
    impact = _break_where_energy(grid, feed, impact_energy, material.ore, convention)
    return impact, _break_where_energy(grid, impact, shear_energy, material.ore, convention)


def _break_where_energy(
    grid: SizeGrid, feed: NDArray[np.float64], energy: NDArray[np.float64], ore: OreBreakage, convention: str
) -> NDArray[np.float64]:
    """One JK breakage event (eq. 2) of the elements that received energy; the others keep their feed
    bit for bit (no air gap, no shear) and are not computed at all."""
    broken = energy != 0.0  # a negative energy goes on to impact_breakage, which refuses it
    if np.all(broken):
        return impact_breakage(grid, feed, energy, ore, convention=convention)
    out = np.array(feed, dtype=float)
    if np.any(broken):
        out[broken] = impact_breakage(grid, feed[broken], energy[broken], ore, convention=convention)
    return out


def loading_bins(coordinates: ArrayLike, masses_kg: ArrayLike, n_bins: int) -> NDArray[np.int64]:
    """Group elements into at most ``n_bins`` bins of similar loading; returns each element's bin.

    A k-d split by mass: starting from one bin of all elements, the bin with the largest mass-weighted
    sum of squared deviations (Σ m |x − x̄|², over the axes of ``coordinates`` (elements, d)) is split
    along its axis of largest spread at its mass median (ties kept together), until there are
    ``n_bins`` bins or none has any spread. Replacing each bin's products by the product at its mean
    loading errs by about ½ f'' × that sum, so the greedy split spends bins where the error is; the
    median keeps bins of similar mass (unlike fixed per-axis quantiles it needs no cube number of
    bins, and it never spends a bin on an empty corner of the loading space).
    """
    x = np.asarray(coordinates, dtype=float)
    m = np.asarray(masses_kg, dtype=float)
    if x.ndim != 2 or m.shape != x.shape[:1]:
        raise ValueError(
            f"coordinates {x.shape} must be (elements, axes) with one mass per element {m.shape}"
        )
    if isinstance(n_bins, bool) or not isinstance(n_bins, int | np.integer) or n_bins < 1:
        raise ValueError(f"energy_bins must be a positive integer, got {n_bins!r}")
    if not np.all(np.isfinite(x)):
        raise ValueError("element loading coordinates must be finite")
    bins = np.zeros(x.shape[0], dtype=np.int64)
    if x.shape[0] == 0:
        return bins
    # each bin keeps its members sorted along every axis, so a split is a cut and a stable filter
    heap: list[tuple[float, int, int, list[NDArray[np.intp]]]] = []  # (−Σ sse, tie-break, axis, members)
    counter = itertools.count()
    on_low = np.zeros(x.shape[0], dtype=bool)

    def push(members: list[NDArray[np.intp]]) -> None:
        sse = _spread(x[members[0]], m[members[0]])
        if members[0].size > 1 and sse.max() > 0.0:
            heapq.heappush(heap, (-float(sse.sum()), next(counter), int(np.argmax(sse)), members))

    push([np.argsort(x[:, k], kind="stable") for k in range(x.shape[1])])
    n = 1
    while n < n_bins and heap:
        _, _, axis, members = heapq.heappop(heap)
        order = members[axis]
        values = x[order, axis]
        mass = np.cumsum(m[order])
        cut = values[min(int(np.searchsorted(mass, 0.5 * mass[-1])), order.size - 1)]
        split = int(np.searchsorted(values, cut, side="left"))  # below the median value …
        if split == 0:
            split = int(np.searchsorted(values, cut, side="right"))  # … or up to it if none is below
        low, high = order[:split], order[split:]
        bins[high] = n
        n += 1
        on_low[low] = True
        sides = [(k_order[on_low[k_order]], k_order[~on_low[k_order]]) for k_order in members]
        on_low[low] = False
        push([lo for lo, _ in sides])
        push([hi for _, hi in sides])
    return bins


def _spread(x: NDArray[np.float64], m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Σ m (x − x̄)² per axis (x̄ the mass-weighted mean); exactly 0 along an axis of equal values."""
    total = m.sum()
    if total <= 0.0:
        return np.zeros(x.shape[1])
    deviation = x - x[0]  # exact zeros where every value equals the first
    mean = (m @ deviation) / total
    return m @ (deviation - mean) ** 2


def mass_weighted_mean(retained: ArrayLike, masses_kg: ArrayLike) -> NDArray[np.float64]:
    """Blend element PSDs (elements, n) weighted by element mass: the drawpoint PSD of a window."""
    weights = np.asarray(masses_kg, dtype=float)
    if weights.ndim != 1 or np.any(weights < 0.0) or weights.sum() <= 0.0:
        raise ValueError("element masses must be a 1-D array of non-negative values with a positive sum")
    return np.einsum("e,ei->i", weights / weights.sum(), np.asarray(retained, dtype=float))
