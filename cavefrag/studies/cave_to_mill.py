"""The cave-to-mill job: each window's PSD figures with their errors (``summary.json``) and the curves
of the paper's Fig. 7 (primary → drawpoint windows → each device → SAG feed), for
``workflow/scripts/cave_to_mill.py``; :func:`cavefrag.charts.psd.cave_to_mill_chart` draws them.

Figures are P50, P80, % < 1 mm and % oversize (:func:`cavefrag.comminution.psd.summary_statistics`),
rounded to their errors (:mod:`cavefrag.hybrid.precision`).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_flowsheet
from cavefrag.comminution.psd import SizeGrid
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import read_json, write_json
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.hybrid.precision import error_record, p80_text, rounded, window_errors
from cavefrag.studies.uncertainty.study import band_label, read_bands

Figures = dict[str, dict[str, float]]
"""``{stage: {figure: value}}`` of one window."""
Errors = dict[str, dict[str, dict[str, float]]]
"""``{stage: {figure: figure_error(...)}}`` of one window (:func:`cavefrag.hybrid.precision.stage_errors`)."""

UNITS = {"p50_m": "m", "p80_m": "m", "percent_below_1mm": "%", "percent_oversize": "% above oversize_m"}
DIGITS = (
    "each figure is rounded to its error (first significant digit, two when it starts with 1): the "
    "realisation error from the window's batches of draw time and the numerical error (DEM draw "
    "speed, size grid) in quadrature (errors, cavefrag.hybrid.precision); without an error (nominal "
    "cave, primary) 3 digits"
)
"""What ``summary.json`` says of its digits."""


@dataclass(frozen=True)
class MillChain:
    """The curves of the cave-to-mill chart: ``(legend, passing)`` in chain order at ``sizes_m``, the
    P5/P95 band of each (or None without an uncertainty study) with their legend text, the measured
    SAG feed ``(sizes_m, passing)`` if any, and the title."""

    sizes_m: NDArray[np.float64]
    curves: list[tuple[str, NDArray[np.float64]]]
    band_pairs: list[tuple[NDArray, NDArray]] | None
    band_label: str
    measured_sag_feed: tuple[NDArray[np.float64], NDArray[np.float64]] | None
    title: str


def window_figures(
    grid: SizeGrid,
    psds: Mapping[tuple[str, str], NDArray[np.float64]],
    windows: Sequence[str],
    stages: Sequence[str],
    oversize_m: float,
) -> dict[str, Figures]:
    """Each window's figures per stage from its PSDs ``psds[window, stage]``."""
    return {
        w: {stage: psd.summary_statistics(grid, psds[w, stage], oversize_m) for stage in stages}
        for w in windows
    }


def cave_to_mill_summary(
    grid: SizeGrid,
    primary: NDArray[np.float64],
    figures: Mapping[str, Figures],
    errors: Mapping[str, Errors] | None,
    oversize_m: float,
    loading: str,
    resolution: Mapping[str, Any] | None,
) -> dict[str, Any]:
    """``summary.json``: the primary's and every window's figures rounded to their errors (3 digits
    without), the errors, the DEM's resolution of the layout (``resolution.json``, a DEM cave) and the
    SAG feed (the last stage of ``figures``) of the last window."""
    windows = list(figures)
    summary = {
        "cave_loading": loading,
        "oversize_m": oversize_m,
        "units": UNITS,
        "digits": DIGITS,
        "primary": rounded({"primary": psd.summary_statistics(grid, primary, oversize_m)}, None)["primary"],
        "windows": {w: rounded(figures[w], errors[w] if errors else None) for w in windows},
        "errors": {w: error_record(errors[w]) for w in windows} if errors else None,
    }
    if resolution is not None:
        summary["resolution"] = resolution
    last = windows[-1]
    summary["sag_feed"] = {"window": last, **summary["windows"][last][list(figures[last])[-1]]}
    return summary


def chain_curves(
    primary: NDArray[np.float64],
    psds: Mapping[tuple[str, str], NDArray[np.float64]],
    windows: Sequence[str],
    stages: Sequence[str],
    figures: Mapping[str, Figures],
    errors: Mapping[str, Errors] | None,
    primary_p80_m: float,
) -> tuple[list[tuple[str, NDArray[np.float64]]], list[tuple[str, str]]]:
    """The chart's ``(legend, passing)`` curves in chain order: the primary, every window's drawpoint,
    then the last window's circuit devices after the drawpoint; each legend with its P80 and the error
    it has. Also the ``(window, stage)`` of each curve (the primary's is the first window's)."""
    last = windows[-1]
    circuit = stages[stages.index("drawpoint") + 1 :]
    keys = (
        [(windows[0], "primary")] + [(w, "drawpoint") for w in windows] + [(last, stage) for stage in circuit]
    )

    def label(name: str, w: str, stage: str) -> str:
        error = errors[w][stage]["p80_m"]["error"] if errors else None
        return f"{name} ({p80_text(figures[w][stage]['p80_m'], error)})"

    curves = [(f"primary ({p80_text(primary_p80_m, None)})", psd.passing(primary))]
    curves += [(label(f"drawpoint {w}", w, "drawpoint"), psd.passing(psds[w, "drawpoint"])) for w in windows]
    curves += [
        (label(f"{stage.replace('_', ' ')} {last}", last, stage), psd.passing(psds[last, stage]))
        for stage in circuit
    ]
    return curves, keys


def cave_to_mill(
    primary_csv: str | Path,
    stage_csvs: Sequence[str | Path],
    windows: Sequence[str],
    stages: Sequence[str],
    oversize_m: float,
    loading: str,
    ore: Mapping[str, Any],
    devices: Sequence[Mapping[str, Any]],
    description: str,
    band_samples: int,
    summary_json: str | Path,
    log: logging.Logger,
    *,
    batches_csv: str | Path | None = None,
    resolution_json: str | Path | None = None,
    bands_csv: str | Path | None = None,
    measured_sag_feed: str | Path | None = None,
) -> MillChain:
    """Rule ``cave_to_mill``: ``summary.json`` (:func:`cave_to_mill_summary`, written to
    ``summary_json``) and the chain of the chart (returned).

    ``stage_csvs`` are the PSDs of every window (window by window) and stage of ``stages`` (the cave
    stages, the circuit's devices, the SAG feed). A DEM cave has ``batches_csv`` (each window's
    realisation error from its batches, run through the circuit of ``devices`` and ``ore``) and
    ``resolution_json`` (its warnings logged); ``bands_csv`` the uncertainty study's bands;
    ``measured_sag_feed`` a measured SAG feed to draw (an empty value: none)."""
    grid, primary = read_psd_csv(primary_csv)
    paths = iter(stage_csvs)
    psds = {(w, stage): read_psd_csv(next(paths))[1] for w in windows for stage in stages}
    figures = window_figures(grid, psds, windows, stages, oversize_m)
    errors = None
    if batches_csv:  # a DEM cave: each window's realisation error from its batches
        flowsheet = build_flowsheet(devices, OreBreakage.from_config(ore))
        batches = pd.read_csv(batches_csv)
        errors = {
            w: window_errors(grid, batches[batches.window == w], figures[w], flowsheet, oversize_m)
            for w in windows
        }
    resolution = read_json(resolution_json)
    summary = cave_to_mill_summary(grid, primary, figures, errors, oversize_m, loading, resolution)
    if resolution is not None:  # a DEM cave: what the DEM resolves of the layout (docs/cave.md)
        for warning in resolution["warnings"]:
            log.warning("resolution: %s", warning)
    write_json(summary_json, summary)

    curves, keys = chain_curves(primary, psds, windows, stages, figures, errors, summary["primary"]["p80_m"])
    pairs = None
    if bands_csv:
        sampled = read_bands(bands_csv, grid.upper_m)
        pairs = [sampled[key] for key in keys]
    measured = None
    if measured_sag_feed:
        data = read_measured_psd(measured_sag_feed)
        measured = (data.sizes_m, data.passing)
    title = f"{description} ({loading} cave loading)"
    log.info("charted %d stages; SAG feed %s: %s", len(curves), windows[-1], summary["sag_feed"])
    return MillChain(grid.upper_m, curves, pairs, band_label(band_samples), measured, title)


__all__ = ["MillChain", "cave_to_mill", "cave_to_mill_summary", "chain_curves", "window_figures"]
