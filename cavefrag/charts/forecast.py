"""Charts of the per-drawpoint forecast (docs/forecast.md): a heat map of drawpoint × period (P80 and
% oversize, the values in the cells) and small multiples of each drawpoint's PSD per period. They read
the tables of rule ``forecast`` (``forecast/drawpoints.csv``) and ``cave/drawpoint_psds.csv``."""

from __future__ import annotations

import logging
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from cavefrag.charts.common import MM_PER_M, save_png
from cavefrag.comminution import psd
from cavefrag.hybrid.forecast import drawpoint_arrays, drawpoint_name

HEATMAP_COLUMNS = ("drawpoint", "period", "p80_m", "percent_oversize")
PANELS_PER_ROW = 4


def heatmap_figsize(n_drawpoints: int, n_periods: int) -> tuple[float, float]:
    """Figure size (in) of the heat map: two panels side by side, one row per drawpoint (3 in tall at
    least, room for the title, the axis labels and the colour bars of a one-drawpoint sector)."""
    return (4.0 + 2.4 * n_periods, max(3.0, 2.2 + 0.45 * n_drawpoints))


def psds_figsize(n_drawpoints: int) -> tuple[float, float]:
    """Figure size (in) of the small multiples: :data:`PANELS_PER_ROW` panels a row at most."""
    columns = min(n_drawpoints, PANELS_PER_ROW)
    rows = -(-n_drawpoints // PANELS_PER_ROW)
    return (1.0 + 3.2 * columns, 1.0 + 2.8 * rows)


def _grid_of(table: pd.DataFrame, column: str, drawpoints: list[str], periods: list[str]) -> np.ndarray:
    return (
        table.pivot(index="drawpoint", columns="period", values=column)
        .loc[drawpoints, periods]
        .to_numpy(float)
    )


def forecast_heatmap(table: pd.DataFrame, path: str | Path, *, title: str = "") -> Path:
    """Drawpoint × period heat maps of P80 (mm) and % oversize from the wide forecast table, each value
    written in its cell ("–" where the drawpoint drew nothing) with its P5–P95 band below it when the
    table has one (the uncertainty study's)."""
    missing = [c for c in HEATMAP_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"the forecast table lacks column(s) {missing}; expected forecast/drawpoints.csv")
    if table.empty:
        raise ValueError("the forecast table is empty")
    drawpoints = list(dict.fromkeys(table["drawpoint"]))
    periods = list(dict.fromkeys(table["period"]))

    def grids(column: str, scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The column's values and its P5 and P95 (NaN where the table has no band)."""
        values = [
            _grid_of(table, name, drawpoints, periods) * scale
            if name in table
            else np.full((len(drawpoints), len(periods)), np.nan)
            for name in (column, f"{column}_p05", f"{column}_p95")
        ]
        return values[0], values[1], values[2]

    panels = (
        ("P80", *grids("p80_m", MM_PER_M), "P80 (mm)", "viridis", "{:.0f}"),
        ("% oversize", *grids("percent_oversize", 1.0), "oversize (% of mass)", "magma_r", "{:.1f}"),
    )
    banded = any(np.isfinite(p[2]).any() for p in panels)
    fig, axes = plt.subplots(
        1, 2, figsize=heatmap_figsize(len(drawpoints), len(periods)), constrained_layout=True
    )
    for ax, (name, values, low_band, high_band, unit, cmap, fmt) in zip(axes, panels, strict=True):
        shown = np.ma.masked_invalid(values)
        low, high = (np.nanmin(values), np.nanmax(values)) if np.isfinite(values).any() else (0.0, 1.0)
        spread = 0.05 * max(abs(high), 1e-9)  # near-equal cells keep near-equal colours
        if high - low < spread:
            low, high = 0.5 * (low + high - spread), 0.5 * (low + high + spread)
        colours = plt.get_cmap(cmap).with_extremes(bad="0.9")
        image = ax.imshow(shown, cmap=colours, vmin=low, vmax=high, aspect="auto")
        for (i, j), value in np.ndenumerate(values):
            red, green, blue, _ = image.cmap(image.norm(value)) if np.isfinite(value) else (1, 1, 1, 1)
            colour = "white" if 0.299 * red + 0.587 * green + 0.114 * blue < 0.5 else "black"
            text = fmt.format(value) if np.isfinite(value) else "–"
            if np.isfinite(value) and np.isfinite(low_band[i, j]):
                text += f"\n{fmt.format(low_band[i, j])}–{fmt.format(high_band[i, j])}"
            ax.text(
                j, i, text, ha="center", va="center", fontsize="x-small" if banded else "small", color=colour
            )
        ax.set_xticks(range(len(periods)), periods)
        ax.set_yticks(range(len(drawpoints)), drawpoints)
        ax.set_xlabel("period (months of the mine)")
        ax.set_ylabel("drawpoint")
        ax.set_title(f"{name} (P5–P95 below)" if banded else name, fontsize="medium")
        bar = fig.colorbar(image, ax=ax, label=unit)
        bar.ax.yaxis.get_major_formatter().set_useOffset(False)
    if title:
        fig.suptitle(title)
    return save_png(fig, path)


def drawpoint_psds_chart(drawpoint_psds: pd.DataFrame, path: str | Path, *, title: str = "") -> Path:
    """One panel per drawpoint: cumulative % passing against size (mm, log), one curve per period of
    ``cave/drawpoint_psds.csv`` (a period the drawpoint drew nothing in has no curve)."""
    if drawpoint_psds.empty:
        raise ValueError("the drawpoint PSD table is empty")
    if "window" not in drawpoint_psds.columns:
        raise ValueError("the drawpoint PSD table lacks column 'window'; expected cave/drawpoint_psds.csv")
    labels = list(dict.fromkeys(drawpoint_psds["window"]))
    grid, retained, mass = drawpoint_arrays(drawpoint_psds, labels)
    n_dp = mass.shape[1]
    columns = min(n_dp, PANELS_PER_ROW)
    rows = -(-n_dp // PANELS_PER_ROW)
    fig, axes = plt.subplots(
        rows,
        columns,
        figsize=psds_figsize(n_dp),
        sharex=True,
        sharey=True,
        squeeze=False,
        constrained_layout=True,
    )
    size_mm = grid.upper_m * MM_PER_M
    for dp, ax in enumerate(axes.ravel()):
        if dp >= n_dp:
            ax.set_visible(False)
            continue
        for k, label in enumerate(labels):
            if mass[k, dp] > 0.0:
                ax.plot(
                    size_mm,
                    100.0 * psd.passing(retained[k, dp]),
                    marker=".",
                    ms=3,
                    color=f"C{k}",
                    label=label,
                )
        ax.set_xscale("log")
        ax.set_title(drawpoint_name(dp), fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
        if dp % columns == 0:
            ax.set_ylabel("cumulative passing (%)")
        if dp >= n_dp - columns:
            ax.set_xlabel("size (mm)")
    axes.ravel()[0].legend(fontsize="small", title="period")
    if title:
        fig.suptitle(title)
    return save_png(fig, path)


def forecast_charts(
    drawpoints_csv: str | Path,
    drawpoint_psds_csv: str | Path,
    *,
    heatmap: str | Path,
    psds: str | Path,
    description: str,
    log: logging.Logger,
) -> None:
    """Rule ``forecast``'s charts from its wide table and the drawpoint PSDs, titled by ``description``."""
    forecast_heatmap(pd.read_csv(drawpoints_csv), heatmap, title=f"{description}: forecast per drawpoint")
    drawpoint_psds_chart(
        pd.read_csv(drawpoint_psds_csv), psds, title=f"{description}: drawpoint PSDs per period"
    )
    log.info("forecast charts: %s, %s", heatmap, psds)


__all__ = ["drawpoint_psds_chart", "forecast_charts", "forecast_heatmap", "heatmap_figsize", "psds_figsize"]
