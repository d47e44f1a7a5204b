"""How many digits a cave forecast has: the realisation error of a window's PSD figures and honest rounding.

A window's drawpoint PSD is the mass-weighted mean over the elements drawn in it; which elements come
down, and how they were loaded, is one realisation of a chaotic granular flow. Its scatter is
estimated inside every run by **batch means**: the window is cut into :data:`BATCHES` consecutive
stretches of draw time, each stretch's PSD figures are computed as the window's are, and the standard
error of the window's figure is sd(batches)/√B (the batches are drawn at different times, so they are
close to independent once the flow has forgotten the fill; ``benchmarks/bench_cave_fills.py`` checks
this estimate against the scatter between DEM fills of other seeds). The draw-speed (numerical) error
of the DEM is added in quadrature from :data:`DRAW_SPEED_ERROR`.

Figures are then printed to the first significant digit of their error (two when it starts with 1):
:func:`honest_round`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.comminution.circuit import run_flowsheet
from cavefrag.comminution.devices import Device
from cavefrag.comminution.psd import SQRT2, SizeGrid, summary_statistics
from cavefrag.core.rounding import decimals_of, honest_round, significant
from cavefrag.core.stages import CAVE_STAGES, SAG_FEED_STAGE
from cavefrag.hybrid.windows import Window

BATCHES = 4
"""Consecutive stretches of draw time per window for the batch-means error."""

DRAW_SPEED_ERROR = {"p50_m": 0.008, "p80_m": 0.001, "percent_below_1mm": 0.17}
"""Error of the DEM's accelerated draw at the default ``cave.draw.event_steps`` = 800 against 1600
(docs/speed_accuracy.md, study sector): relative for P50 and P80, percentage points for % < 1 mm."""

SIZE_GRID_ERROR = {
    "p50_m": {SQRT2: 0.0093, 2.0: 0.067},
    "p80_m": {SQRT2: 0.0008, 2.0: 0.018},
    "percent_below_1mm": {SQRT2: 0.015, 2.0: 0.33},
    "percent_oversize": {SQRT2: 0.44, 2.0: 1.93},
}
"""Error of the figures from the sieve series (``size_classes.ratio``) against the ⁴√2 series
(docs/speed_accuracy.md, comminution; relative for P50 and P80, percentage points otherwise; for %
oversize the largest passing error over the sieves)."""

RELATIVE_FIGURES = ("p50_m", "p80_m")
"""Figures whose error is relative (the others, percentages, in percentage points)."""


def batch_windows(windows: Sequence[Window], batches: int = BATCHES) -> list[Window]:
    """Each window cut into ``batches`` equal stretches of draw months, in order (window k's batches
    are entries k·B … k·B + B − 1)."""
    if batches < 2:
        raise ValueError(f"batches must be ≥ 2 for a scatter, got {batches!r}")
    out = []
    for window in windows:
        edges = np.linspace(window.start_month, window.end_month, batches + 1)
        out += [Window(float(a), float(b)) for a, b in itertools.pairwise(edges)]
    return out


def batch_error(values: Sequence[float]) -> float:
    """Standard error of the mean of batch values, sd/√B (sample sd; NaN with fewer than 2 values)."""
    v = np.asarray([x for x in values if math.isfinite(x)], dtype=float)
    if v.size < 2:
        return math.nan
    return float(v.std(ddof=1) / math.sqrt(v.size))


def size_grid_error(name: str, ratio: float) -> float:
    """Error of a figure from the sieve series of ``ratio`` (:data:`SIZE_GRID_ERROR`, linear in
    ln ratio between the measured ratios, their end values beyond them)."""
    table = SIZE_GRID_ERROR.get(name)
    if table is None:
        return 0.0
    ratios = sorted(table)
    return float(np.interp(math.log(ratio), [math.log(r) for r in ratios], [table[r] for r in ratios]))


def figure_error(
    name: str, value: float, batch_values: Sequence[float], grid_ratio: float
) -> dict[str, float]:
    """A figure with its errors (same units as the figure): realisation (batch means), numerical
    (draw speed and size grid in quadrature), and their quadrature sum ``error``; ``value`` rounded to
    that error (:func:`honest_round`)."""
    realisation = batch_error(batch_values)
    scale = abs(value) if name in RELATIVE_FIGURES else 1.0
    numerical = scale * math.hypot(DRAW_SPEED_ERROR.get(name, 0.0), size_grid_error(name, grid_ratio))
    total = math.hypot(realisation, numerical) if math.isfinite(realisation) else numerical
    return {
        "value": honest_round(value, total) if total > 0.0 else three_digits(name, value),
        "error": significant(total),
        "realisation_error": significant(realisation),
        "numerical_error": significant(numerical),
    }


def three_digits(name: str, value: float) -> float:
    """A figure without an error estimate: 3 significant digits, percentages also to 0.01 pp."""
    if value == 0.0:
        return 0.0  # never -0.0 (a percentage floored from round-off)
    if not math.isfinite(value):
        return value
    kept = float(f"{value:.3g}")
    return round(kept, 2) if name.startswith("percent") else kept


def stage_errors(
    figures: Mapping[str, Mapping[str, float]],
    batch_figures: Sequence[Mapping[str, Mapping[str, float]]],
    grid_ratio: float,
) -> dict[str, dict[str, dict[str, float]]]:
    """``{stage: {figure: figure_error(...)}}`` of one window from its figures ``{stage: {figure:
    value}}`` and the same figures of each of its batches (stages missing from the batches get the
    numerical error only); ``grid_ratio`` is the sieve series' ratio."""
    return {
        stage: {
            name: figure_error(name, value, [b[stage][name] for b in batch_figures if stage in b], grid_ratio)
            for name, value in values.items()
        }
        for stage, values in figures.items()
    }


def window_errors(
    grid: SizeGrid,
    batches: pd.DataFrame,
    figures: Mapping[str, Mapping[str, float]],
    devices: Sequence[Device],
    oversize_m: float,
) -> dict[str, dict[str, dict[str, float]]]:
    """:func:`stage_errors` of one window from its rows of ``cave/batch_drawpoint_psds.csv`` (columns
    batch, stage, retained per size class) and its figures ``{stage: {figure: value}}``."""
    batch_figures = [
        batch_psd_figures(
            grid,
            {stage: part[part.stage == stage].retained.to_numpy(float) for stage in CAVE_STAGES},
            devices,
            oversize_m,
            SAG_FEED_STAGE,
        )
        for _, part in batches.groupby("batch", sort=False)
    ]
    return stage_errors(figures, batch_figures, float(grid.upper_m[0] / grid.upper_m[1]))


def batch_psd_figures(
    grid: SizeGrid,
    batch_psds: Mapping[str, NDArray[np.float64]],
    devices: Sequence[Device],
    oversize_m: float,
    sag_feed_stage: str,
) -> dict[str, dict[str, float]]:
    """One batch's figures per stage: its cave-stage PSDs (``batch_psds``, keyed by stage, with
    ``drawpoint``) and what the handling circuit makes of its drawpoint PSD, down to the SAG feed."""
    out = {stage: summary_statistics(grid, retained, oversize_m) for stage, retained in batch_psds.items()}
    products = run_flowsheet(grid, batch_psds["drawpoint"], devices)
    for name, product in products:
        out[name] = summary_statistics(grid, product, oversize_m)
    out[sag_feed_stage] = summary_statistics(grid, products[-1][1], oversize_m)
    return out


def rounded(
    figures: Mapping[str, Mapping[str, float]], errors: Mapping[str, Mapping[str, Mapping[str, float]]] | None
) -> dict[str, dict[str, float]]:
    """``{stage: {figure: value}}`` rounded to their errors (:func:`stage_errors`), or to 3 significant
    digits where there is no error estimate (the nominal cave, the primary PSD)."""
    return {
        stage: {k: errors[stage][k]["value"] if errors else three_digits(k, v) for k, v in values.items()}
        for stage, values in figures.items()
    }


def error_record(
    errors: Mapping[str, Mapping[str, Mapping[str, float]]],
) -> dict[str, dict[str, dict[str, float]]]:
    """:func:`stage_errors` without the rounded values: ``{stage: {figure: {error, realisation_error,
    numerical_error}}}``."""
    return {
        stage: {k: {e: v for e, v in f.items() if e != "value"} for k, f in by_stage.items()}
        for stage, by_stage in errors.items()
    }


def p80_text(value_m: float, error_m: float | None) -> str:
    """``P80 143 ± 2 mm`` for a chart legend: mm, with the digits of the error (no ± without one)."""
    if error_m is None or not math.isfinite(error_m) or error_m <= 0.0:
        return f"P80 {1000.0 * three_digits('p80_m', value_m):g} mm"
    value_mm, error_mm = 1000.0 * value_m, 1000.0 * error_m
    digits = max(decimals_of(error_mm), 0)
    return f"P80 {honest_round(value_mm, error_mm):.{digits}f} ± {significant(error_mm):.{digits}f} mm"
