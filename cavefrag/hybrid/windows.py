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

from cavefrag.comminution.psd import SizeGrid
from cavefrag.hybrid.products import CaveMaterial, ElementLoading, cave_products

ELEMENT_MASS_TOLERANCE = 1e-12
"""Largest |Σ retained − 1| of one element's product (mass conservation per element)."""
CHUNK = 2048
"""Elements per chunk of the product computation (memory ≈ 5 n² × 8 bytes per element)."""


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

    Shear: eq. (6) integrates ξ σ dΓ along the path; the products take σ·Γ, so σ is the
    path-averaged mean stress ∫σdΓ / Γ (0 where Γ = 0) and Γ the accumulated strain.
    """
    gamma = drawn["gamma"].to_numpy(float)
    integral = drawn["stress_gamma_pa"].to_numpy(float)
    sigma = np.divide(integral, gamma, out=np.zeros_like(integral), where=gamma > 0.0)
    return ElementLoading(
        fall_height_m=drawn["fall_height_m"].to_numpy(float),
        normal_stress_pa=sigma,
        shear_strain=gamma,
        octahedral_stress_pa=drawn["max_mean_stress_pa"].to_numpy(float),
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
) -> dict[str, NDArray[np.float64]]:
    """Mass-weighted PSD of every group (window × drawpoint) after each cave stage.

    Elements are processed in chunks of :data:`CHUNK`; each element's product is accumulated into its
    group weighted by its mass, so no (elements × classes) array of the whole draw is kept. Returns
    ``{stage: (n_groups, n)}`` (rows of empty groups are NaN) and ``"mass_kg"`` per group.
    """
    masses = np.asarray(masses_kg, dtype=float)
    groups = np.asarray(groups, dtype=np.int64)
    sums: dict[str, NDArray[np.float64]] = {}
    for start in range(0, len(masses), CHUNK):
        rows = slice(start, start + CHUNK)
        products = cave_products(grid, primary, _chunk(loading, rows), material)
        for stage, product in products.items():
            error = np.abs(product.sum(axis=1) - 1.0).max(initial=0.0)
            if not error <= ELEMENT_MASS_TOLERANCE:
                raise ValueError(f"{stage}: an element's product loses mass (|Σ − 1| = {error:.3g})")
            target = sums.setdefault(stage, np.zeros((n_groups, grid.n)))
            np.add.at(target, groups[rows], product * masses[rows, None])
    mass = np.bincount(groups, weights=masses, minlength=n_groups).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = {stage: total / mass[:, None] for stage, total in sums.items()}
    out["mass_kg"] = mass
    return out


def shear_efficiency(cave: Mapping[str, Any], xi_b: Mapping[str, Any] | None) -> tuple[float, dict[str, Any]]:
    """ξ for the cave (number, or the shear-cell study's ξ_B) and a record of where it came from."""
    value = cave["shear_efficiency_xi"]
    if value != "from_shear_cell":
        return float(value), {"source": "config cave.shear_efficiency_xi", "xi": float(value)}
    if xi_b is None:
        raise ValueError("cave.shear_efficiency_xi = 'from_shear_cell' needs the shear-cell xi_b.json")
    study = xi_b["study_xi"]
    xi = float(study["xi_b"])
    if not 0.0 < xi <= 1.0:
        raise ValueError(
            f"the shear-cell ξ_B = {xi!r} is outside (0, 1]: the lab attrition needs more than all the DEM "
            "slip work under this normalisation and K_n; give cave.shear_efficiency_xi as a number"
        )
    return xi, {
        "source": "shear cell study_xi xi_b",
        "xi": xi,
        "xi_se": float(study["xi_b_se"]),
        "normalisation": xi_b["normalisation"],
        "sigma_n_pa": float(study["sigma_n_pa"]),
    }
