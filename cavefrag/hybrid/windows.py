"""Reporting windows (paper §4.1, Fig. 6): drawpoint PSDs as mass-weighted means over drawn elements.

Windows run between consecutive report months, from month 0: ``mine.report_months = [6, 12]`` gives
0–6 and 6–12 months, labelled ``00-06mo`` and ``06-12mo`` (the PSD file names). An element belongs to
the window holding its draw month (half-open ``[start, end)``); the draw stops once every drawpoint
reached the last month, so every drawn element is in a window.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.compression import fractal_limit, shift_weight
from cavefrag.comminution.psd import SizeGrid
from cavefrag.core.constants import ELEMENT_CHUNK
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.products import (
    CaveMaterial,
    ElementEnergies,
    ElementLoading,
    broken_products,
    cave_products,
    loading_bins,
)
from cavefrag.shear_cell.study import cave_xi_b

ELEMENT_MASS_TOLERANCE = 1e-12
"""Largest |Σ retained − 1| of one element's product (mass conservation per element)."""


@dataclass(frozen=True)
class Window:
    start_month: float
    end_month: float

    @property
    def label(self) -> str:
        return f"{_month_text(self.start_month)}-{_month_text(self.end_month)}mo"


def _month_text(month: float) -> str:
    return f"{int(month):02d}" if float(month).is_integer() else f"{month:04.1f}".replace(".", "p")


def reporting_windows(report_months: Sequence[float]) -> list[Window]:
    """Consecutive windows from month 0 through each report month (increasing, positive)."""
    edges = [0.0, *map(float, report_months)]
    if any(b <= a for a, b in itertools.pairwise(edges)):
        raise ValueError(f"mine.report_months = {list(report_months)} must be positive and increasing")
    return [Window(a, b) for a, b in itertools.pairwise(edges)]


def window_index(months: ArrayLike, windows: Sequence[Window]) -> NDArray[np.int64]:
    """Index of the window holding each draw month (``[start, end)``), −1 outside every window."""
    months = np.asarray(months, dtype=float)
    index = np.full(months.shape, -1, dtype=np.int64)
    for k, window in enumerate(windows):
        index[(months >= window.start_month) & (months < window.end_month)] = k
    return index


def element_loading(drawn: pd.DataFrame, void_ratio: float) -> ElementLoading:
    """Each drawn element's own loading from its row of the drawn-element table.

    Shear: eq. (6)'s ξσΓ is ξ times the frictional work per unit bulk volume; σΓ is the slip work
    measured at the element's contacts in the DEM (``slip_work_j``, :mod:`cavefrag.cave.energy`) over
    the element's bulk volume (4/3)πR³(1 + e), so that ξσΓ/ρ_bulk = ξ × slip work per kg: the shear
    energy can never exceed what the draw dissipated by friction. The products take σ·Γ; Γ is the
    accumulated strain (1 where it is 0) and σ = slip work per bulk volume / Γ.

    Compression: Hardin's σ_oct is the largest time-mean of the mean stress over one strain interval
    (``max_interval_mean_stress_pa``), not the largest sampled value, which grows as sampling gets
    denser.
    """
    gamma = drawn["gamma"].to_numpy(float)
    volume = 4.0 / 3.0 * np.pi * drawn["radius_m"].to_numpy(float) ** 3 * (1.0 + float(void_ratio))
    work_density = drawn["slip_work_j"].to_numpy(float) / volume
    strain = np.where(gamma > 0.0, gamma, 1.0)
    return ElementLoading(
        fall_height_m=drawn["fall_height_m"].to_numpy(float),
        normal_stress_pa=work_density / strain,
        shear_strain=strain,
        octahedral_stress_pa=drawn["max_interval_mean_stress_pa"].to_numpy(float),
        void_ratio=np.full(len(drawn), float(void_ratio)),
    )


def _chunk(loading: ElementLoading, rows: slice) -> ElementLoading:
    return ElementLoading(**{k: np.asarray(v)[rows] for k, v in loading.__dict__.items()})


def window_products(
    grid: SizeGrid,
    primary: ArrayLike,
    loading: ElementLoading,
    material: CaveMaterial,
    masses_kg: ArrayLike,
    groups: ArrayLike,
    n_groups: int,
    energy_bins: int | None = None,
) -> dict[str, NDArray[np.float64]]:
    """Mass-weighted PSD of every group (window × drawpoint) after each cave stage.

    ``energy_bins = None`` (exact): every element's own product. Elements are processed in chunks of
    :data:`cavefrag.core.constants.ELEMENT_CHUNK`; each element's product is accumulated into its group
    weighted by its mass, so no (elements × classes) array of the whole draw is kept.

    ``energy_bins = k``: the elements are grouped into at most k bins of similar impact and shear
    energy (eqs. 5 and 6; :func:`cavefrag.hybrid.products.loading_bins`), and the elements of a group
    in one bin share one impact and one shear product, at their mass-weighted mean energies (clipped
    into their range, so equal loadings give that loading's product exactly). Compression is linear
    in the shift's weight w (:func:`cavefrag.comminution.compression.fractal_shift`), so each element's
    own w (its Hardin B_r on the shared shear product) is averaged instead of binning σ_oct and e. The
    group's PSD blends the shared products by mass. A bin's first-order error cancels (its mean is the
    mean of that group's elements in it), leaving about ½ f'' × the bin's energy spread.

    Returns ``{stage: (n_groups, n)}`` (rows of empty groups are NaN) and ``"mass_kg"`` per group,
    the same Σ element masses either way.
    """
    masses = np.asarray(masses_kg, dtype=float)
    groups = np.asarray(groups, dtype=np.int64)
    mass = np.bincount(groups, weights=masses, minlength=n_groups).astype(float)
    if energy_bins is None:
        sums = _element_sums(grid, primary, loading, material, masses, groups, n_groups)
        with np.errstate(invalid="ignore", divide="ignore"):
            out = {stage: total / mass[:, None] for stage, total in sums.items()}
    else:
        out = _binned_products(grid, primary, loading, material, masses, groups, mass, energy_bins)
    out["mass_kg"] = mass
    return out


def _element_sums(
    grid: SizeGrid,
    primary: ArrayLike,
    loading: ElementLoading,
    material: CaveMaterial,
    masses: NDArray[np.float64],
    groups: NDArray[np.int64],
    n_groups: int,
) -> dict[str, NDArray[np.float64]]:
    """Σ m_e × product_e per group and stage, one product per element."""
    sums = {stage: np.zeros((n_groups, grid.n)) for stage in CAVE_STAGES}
    for start in range(0, len(masses), ELEMENT_CHUNK):
        rows = slice(start, start + ELEMENT_CHUNK)
        products = cave_products(grid, primary, _chunk(loading, rows), material)
        for stage, product in products.items():
            _check_element_mass(stage, product)
            np.add.at(sums[stage], groups[rows], product * masses[rows, None])
    return sums


@dataclass(frozen=True)
class LoadingPairs:
    """Elements grouped into (group, energy bin) pairs, each pair sharing one product.

    ``member``: each element's pair; ``group``, ``mass_kg``: each pair's group and mass; ``exact``:
    one pair per element (no bins), where :meth:`mean` is the identity.
    """

    member: NDArray[np.int64]
    group: NDArray[np.int64]
    mass_kg: NDArray[np.float64]
    order: NDArray[np.int64]
    starts: NDArray[np.int64]
    share: NDArray[np.float64]
    exact: bool

    @classmethod
    def of(cls, groups: ArrayLike, bins: ArrayLike | None, masses_kg: ArrayLike) -> LoadingPairs:
        """Pairs of each element's group and bin (``bins`` None: every element its own pair)."""
        groups = np.asarray(groups, dtype=np.int64)
        masses = np.asarray(masses_kg, dtype=float)
        if bins is None:
            member = np.arange(masses.size)
        else:
            bins = np.asarray(bins, dtype=np.int64)
            member = np.unique(groups * (int(bins.max()) + 1) + bins, return_inverse=True)[1].ravel()
        count = int(member.max()) + 1 if member.size else 0
        group = np.zeros(count, dtype=np.int64)
        group[member] = groups
        mass = np.bincount(member, weights=masses, minlength=count)
        order = np.argsort(member, kind="stable")
        starts = np.flatnonzero(np.r_[True, np.diff(member[order]) != 0])
        element_mass = mass[member]
        share = np.divide(masses, element_mass, out=np.zeros_like(masses), where=element_mass > 0.0)
        return cls(member, group, mass, order, starts, share, bins is None)

    @property
    def count(self) -> int:
        return int(self.group.size)

    def mean(self, values: ArrayLike) -> NDArray[np.float64]:
        """Mass-weighted mean per pair of per-element ``values`` (..., elements), clipped into the
        pair's range (equal values give that value; a massless pair its smallest)."""
        values = np.asarray(values, dtype=float)
        if self.exact:
            return values
        ordered = values[..., self.order]
        low = np.minimum.reduceat(ordered, self.starts, axis=-1)
        high = np.maximum.reduceat(ordered, self.starts, axis=-1)
        total = np.add.reduceat(ordered * self.share[self.order], self.starts, axis=-1)
        return np.clip(np.where(self.mass_kg > 0.0, total, low), low, high)


def _binned_products(
    grid: SizeGrid,
    primary: ArrayLike,
    loading: ElementLoading,
    material: CaveMaterial,
    masses: NDArray[np.float64],
    groups: NDArray[np.int64],
    group_mass: NDArray[np.float64],
    energy_bins: int,
) -> dict[str, NDArray[np.float64]]:
    """Group PSDs from one impact and shear product per (group, energy bin) at the pair's mean energies,
    and a compression whose weight is the pair's mean of every element's own weight."""
    if masses.size == 0:
        return {stage: np.full((group_mass.size, grid.n), np.nan) for stage in CAVE_STAGES}
    energies = ElementEnergies.of(loading, material)
    bins = loading_bins(energies.coordinates(material.ore), masses, energy_bins)
    pairs = LoadingPairs.of(groups, bins, masses)
    impact, shear = broken_products(
        grid, primary, pairs.mean(energies.impact_j_per_kg), pairs.mean(energies.shear_j_per_kg), material
    )
    # compression is linear in its weight w (Hardin's B_r scaled by the limit grading's span): average
    # each element's own w on the pair's shear product instead of taking w at a mean B_r
    ultimate, b_p0, span = fractal_limit(grid, shear, material.fractal_dimension)
    w = pairs.mean(shift_weight(energies.relative_breakage, b_p0[pairs.member], span[pairs.member]))
    compressed = (1.0 - w[:, None]) * shear + w[:, None] * ultimate
    with np.errstate(invalid="ignore", divide="ignore"):
        weight = pairs.mass_kg / group_mass[pairs.group]
    out = {}
    for stage, product in zip(CAVE_STAGES, (impact, shear, compressed), strict=True):
        _check_element_mass(stage, product)
        total = np.zeros((group_mass.size, grid.n))
        np.add.at(total, pairs.group, product * weight[:, None])
        total[~(group_mass > 0.0)] = np.nan
        out[stage] = total
    return out


def _check_element_mass(stage: str, product: NDArray[np.float64]) -> None:
    error = np.abs(product.sum(axis=1) - 1.0).max(initial=0.0)
    if not error <= ELEMENT_MASS_TOLERANCE:
        raise ValueError(f"{stage}: an element's product loses mass (|Σ − 1| = {error:.3g})")


def shear_efficiency(cave: Mapping[str, Any], xi_b: Mapping[str, Any] | None) -> tuple[float, dict[str, Any]]:
    """ξ for the cave (number, or the shear-cell study's ξ_B) and a record of where it came from."""
    value = cave["shear_efficiency_xi"]
    if value != "from_shear_cell":
        return float(value), {"source": "config cave.shear_efficiency_xi", "xi": float(value)}
    if xi_b is None:
        raise ValueError("cave.shear_efficiency_xi = 'from_shear_cell' needs the shear-cell xi_b.json")
    xi, xi_se = cave_xi_b(xi_b)
    if not 0.0 < xi <= 1.0:
        raise ValueError(
            f"the shear-cell ξ_B = {xi!r} is outside (0, 1]: the lab attrition needs more than all the DEM "
            "slip work with the lab material's A and b (attrition.lab_material); give "
            "cave.shear_efficiency_xi as a number"
        )
    calibration = xi_b["breakage_calibration"]
    return xi, {
        "source": "shear cell breakage_calibration xi_b",
        "xi": xi,
        "xi_se": xi_se,
        "lab_material": calibration["lab_material"],
        "sigma_n_pa": float(calibration["sigma_n_pa"]),
    }
