"""The hybrid prediction of a drawn sector (paper §4.1): every drawn element's own product, blended into
drawpoint PSDs per reporting window, per drawpoint and for the whole sector.

Inputs are the DEM's draw log and element histories (never re-run for a change of ξ, ore or air
gap) and the mine's primary PSD. ``DrawnSector.predict(material)`` is what the workflow charts and
what the back-analysis of ξ calls repeatedly.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.cave.draw_log import DrawLog
from cavefrag.cave.elements import drawn_loading
from cavefrag.cave.history_file import read_draw_attributes, read_element_table
from cavefrag.comminution.compression import void_ratio_from_porosity
from cavefrag.comminution.psd import SizeGrid
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.hybrid.windows import Window, element_loading, reporting_windows, window_index, window_products

MASS_TOLERANCE = 1e-12
"""Largest |Σ retained − 1| of a window's blended PSD (mass conservation per window)."""


@dataclass(frozen=True)
class SectorPrediction:
    """PSDs (retained fractions) per stage: ``sector[stage]`` is (windows, n), ``drawpoints[stage]`` is
    (windows, drawpoints, n) (NaN rows where a drawpoint drew nothing in a window)."""

    windows: tuple[Window, ...]
    sector: dict[str, NDArray[np.float64]]
    drawpoints: dict[str, NDArray[np.float64]]
    window_mass_kg: NDArray[np.float64]
    drawpoint_mass_kg: NDArray[np.float64]


@dataclass(frozen=True)
class DrawnSector:
    """The drawn elements of one DEM draw with their loadings, ready for any material (ξ, ore)."""

    grid: SizeGrid
    primary: NDArray[np.float64]
    drawn: pd.DataFrame
    windows: tuple[Window, ...]
    n_drawpoints: int
    void_ratio: float
    warm_up: Mapping[str, float] = field(
        default_factory=lambda: {"months": 0.0, "elements_drawn": 0, "drawn_kg": 0.0}
    )
    """The warm-up draw before month 0: its DEM months, and the elements and mass it drew (not reported)."""
    overshoot: Mapping[str, float] = field(default_factory=lambda: {"elements_drawn": 0, "drawn_kg": 0.0})
    """What the last extraction of each drawpoint drew past the end of its plan (the DEM draws a whole
    extraction zone at a time; the elements whose middle is past the last window are not reported)."""

    @classmethod
    def from_files(
        cls,
        histories_path: str | Path,
        draw_log_csv: str | Path,
        grid: SizeGrid,
        primary: NDArray[np.float64],
        mine: Mapping[str, Any],
        cave: Mapping[str, Any],
    ) -> DrawnSector:
        """Join the draw log with the element table; each element's fall height from the air gap."""
        table = read_element_table(histories_path)
        warm_up_months, n_drawpoints = read_draw_attributes(histories_path)
        log_table = pd.read_csv(draw_log_csv)
        log = DrawLog(log_table)
        everything = drawn_loading(log, table, cave["air_gap_m"], cave.get("air_gap_table"), warm_up_months)
        windows = tuple(reporting_windows(mine["report_months"]))
        months = everything["month"].to_numpy()
        warm_up, beyond = months < 0.0, months >= windows[-1].end_month  # before month 0, after the plan
        drawn = everything[~warm_up & ~beyond].reset_index(drop=True)
        drawn["window"] = window_index(drawn["month"].to_numpy(), windows)
        outside = drawn[drawn["window"] < 0]
        if len(outside):
            raise ValueError(
                f"{len(outside)} drawn elements have draw months outside the reporting windows "
                f"(e.g. {outside['month'].iloc[0]:.4g}); the draw and mine.report_months disagree"
            )
        if n_drawpoints is None:  # a history file from before the count was recorded
            n_drawpoints = int(drawn["drawpoint"].max()) + 1 if len(drawn) else 0
        void_ratio = void_ratio_from_porosity(mine["bulk_porosity"])
        record = {
            "months": warm_up_months,
            "elements_drawn": int(warm_up.sum()),
            "drawn_kg": float(everything.loc[warm_up, "mass_kg"].sum()),
        }
        overshoot = {
            "elements_drawn": int(beyond.sum()),
            "drawn_kg": float(everything.loc[beyond, "mass_kg"].sum()),
        }
        return cls(grid, primary, drawn, windows, n_drawpoints, void_ratio, record, overshoot)

    def with_windows(self, windows: Sequence[Window]) -> DrawnSector:
        """The same drawn elements grouped into other windows (e.g. :func:`cavefrag.hybrid.precision.
        batch_windows`); every element must fall in one of them."""
        drawn = self.drawn.copy()
        drawn["window"] = window_index(drawn["month"].to_numpy(), windows)
        if np.any(drawn["window"] < 0):
            raise ValueError("some drawn elements fall outside the given windows")
        return dataclasses.replace(self, drawn=drawn, windows=tuple(windows))

    def predict(self, material: CaveMaterial, energy_bins: int | None = None) -> SectorPrediction:
        """Per-stage PSDs per window and drawpoint (mass-weighted over the elements drawn there);
        ``energy_bins``: None for every element's own product, else that many energy bins
        (:func:`cavefrag.hybrid.windows.window_products`)."""
        n_w, n_dp = len(self.windows), self.n_drawpoints
        groups = self.drawn["window"].to_numpy() * n_dp + self.drawn["drawpoint"].to_numpy()
        masses = self.drawn["mass_kg"].to_numpy(float)
        result = window_products(
            self.grid,
            self.primary,
            element_loading(self.drawn, self.void_ratio),
            material,
            masses,
            groups,
            n_w * n_dp,
            energy_bins=energy_bins,
        )
        mass = result.pop("mass_kg").reshape(n_w, n_dp)
        drawpoints = {stage: result[stage].reshape(n_w, n_dp, self.grid.n) for stage in CAVE_STAGES}
        window_mass = mass.sum(axis=1)
        sector = {
            stage: np.einsum("wk,wkn->wn", mass, np.nan_to_num(drawpoints[stage])) / window_mass[:, None]
            for stage in CAVE_STAGES
        }
        for stage, psds in sector.items():
            error = np.abs(psds.sum(axis=1) - 1.0).max(initial=0.0)
            if not error <= MASS_TOLERANCE:
                raise ValueError(f"{stage}: window PSDs do not sum to 1 (error {error:.3g})")
        return SectorPrediction(self.windows, sector, drawpoints, window_mass, mass)


def drawn_mass_check(
    drawn: pd.DataFrame, draw_log_total_kg: float, warm_up_kg: float = 0.0, overshoot_kg: float = 0.0
) -> dict[str, float]:
    """Mass drawn = Σ element masses (+ what the warm-up and the overshoot past the plan drew) = Σ over
    windows (relative differences)."""
    by_window = drawn.groupby("window")["mass_kg"].sum().sum()
    total = float(drawn["mass_kg"].sum())
    return {
        "drawn_kg": total,
        "warm_up_drawn_kg": float(warm_up_kg),
        "overshoot_drawn_kg": float(overshoot_kg),
        "windows_kg": float(by_window),
        "relative_difference_log_vs_elements": abs(total + warm_up_kg + overshoot_kg - draw_log_total_kg)
        / draw_log_total_kg,
        "relative_difference_windows_vs_elements": abs(float(by_window) - total) / total,
    }
