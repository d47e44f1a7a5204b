"""Fig.-7-like chart (primary → drawpoint windows → each device → SAG feed) and the per-window summary."""

import json
from pathlib import Path

import pandas as pd

from cavefrag.charts.psd import Bands, cave_to_mill_dem_chart
from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_flowsheet
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.hybrid.precision import error_record, p80_text, rounded, window_errors
from cavefrag.studies.uncertainty.study import band_label, read_bands

log = log_to(snakemake.log[0])
windows, stages, oversize_m = snakemake.params.windows, snakemake.params.stages, snakemake.params.oversize_m
grid, primary = read_psd_csv(snakemake.input.primary)
paths = iter(snakemake.input.stages)
psds = {(w, stage): read_psd_csv(next(paths))[1] for w in windows for stage in stages}


figures = {
    w: {stage: psd.summary_statistics(grid, psds[w, stage], oversize_m) for stage in stages} for w in windows
}
errors = None
if snakemake.input.get("batches"):  # a DEM cave: each window's realisation error from its batches
    devices = build_flowsheet(snakemake.params.devices, OreBreakage.from_config(snakemake.params.ore))
    batches = pd.read_csv(snakemake.input.batches)
    errors = {
        w: window_errors(grid, batches[batches.window == w], figures[w], devices, oversize_m) for w in windows
    }
summary = {
    "cave_loading": snakemake.params.loading,
    "oversize_m": oversize_m,
    "units": {"p50_m": "m", "p80_m": "m", "percent_below_1mm": "%", "percent_oversize": "% above oversize_m"},
    "digits": (
        "each figure is rounded to its error (first significant digit, two when it starts with 1): the "
        "realisation error from the window's batches of draw time and the numerical error (DEM draw "
        "speed, size grid) in quadrature (errors, cavefrag.hybrid.precision); without an error (nominal "
        "cave, primary) 3 digits"
    ),
    "primary": rounded({"primary": psd.summary_statistics(grid, primary, oversize_m)}, None)["primary"],
    "windows": {w: rounded(figures[w], errors[w] if errors else None) for w in windows},
    "errors": {w: error_record(errors[w]) for w in windows} if errors else None,
}
if snakemake.input.get("resolution"):  # a DEM cave: what the DEM resolves of the layout (docs/cave.md)
    summary["resolution"] = json.loads(Path(snakemake.input.resolution).read_text())
    for warning in summary["resolution"]["warnings"]:
        log.warning("resolution: %s", warning)
last = windows[-1]
summary["sag_feed"] = {"window": last, **summary["windows"][last][stages[-1]]}
write_json(snakemake.output.summary, summary)
circuit = stages[stages.index("drawpoint") + 1 :]
keys = [(windows[0], "primary")] + [(w, "drawpoint") for w in windows] + [(last, stage) for stage in circuit]


def label(name: str, w: str, stage: str) -> str:
    """Legend entry: the stage, and its P80 with the error it has (summary.json)."""
    error = errors[w][stage]["p80_m"]["error"] if errors else None
    return f"{name} ({p80_text(figures[w][stage]['p80_m'], error)})"


chain = [(f"primary ({p80_text(summary['primary']['p80_m'], None)})", psd.passing(primary))]
chain += [(label(f"drawpoint {w}", w, "drawpoint"), psd.passing(psds[w, "drawpoint"])) for w in windows]
chain += [
    (label(f"{stage.replace('_', ' ')} {last}", last, stage), psd.passing(psds[last, stage]))
    for stage in circuit
]
bands = None
if snakemake.input.get("bands"):
    sampled = read_bands(snakemake.input.bands, grid.upper_m)
    bands = Bands([sampled[key] for key in keys], band_label(snakemake.params.band_samples))
measured = None
if snakemake.input.measured_sag_feed:
    data = read_measured_psd(snakemake.input.measured_sag_feed)
    measured = (data.sizes_m, data.passing)
title = f"{snakemake.params.description} ({snakemake.params.loading} cave loading)"
cave_to_mill_dem_chart(
    grid.upper_m, chain, snakemake.output.chart, measured_sag_feed=measured, bands=bands, title=title
)
log.info("charted %d stages; SAG feed %s: %s", len(chain), last, summary["sag_feed"])
