"""Fig.-7-like chart (primary → drawpoint windows → each device → SAG feed) and the per-window summary."""

from cavefrag.cave_plots import Bands, cave_to_mill_dem_chart
from cavefrag.comminution import psd
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.logsetup import log_to
from cavefrag.studies.uncertainty import band_label, read_bands
from cavefrag.tables import read_psd_csv, write_json

log = log_to(snakemake.log[0])
windows, stages, oversize_m = snakemake.params.windows, snakemake.params.stages, snakemake.params.oversize_m
grid, primary = read_psd_csv(snakemake.input.primary)
paths = iter(snakemake.input.stages)
psds = {(w, stage): read_psd_csv(next(paths))[1] for w in windows for stage in stages}


def statistics(retained):
    stats = psd.summary_statistics(grid, retained)
    stats["percent_oversize"] = 100.0 * (1.0 - float(psd.passing_at(grid, retained, oversize_m)))
    return stats


summary = {
    "cave_loading": snakemake.params.loading,
    "oversize_m": oversize_m,
    "units": {"p50_m": "m", "p80_m": "m", "percent_below_1mm": "%", "percent_oversize": "% above oversize_m"},
    "primary": statistics(primary),
    "windows": {w: {stage: statistics(psds[w, stage]) for stage in stages} for w in windows},
}
last = windows[-1]
summary["sag_feed"] = {"window": last, **summary["windows"][last][stages[-1]]}
write_json(snakemake.output.summary, summary)
circuit = stages[stages.index("drawpoint") + 1 :]
keys = [(windows[0], "primary")] + [(w, "drawpoint") for w in windows] + [(last, stage) for stage in circuit]
chain = [("primary", psd.passing(primary))]
chain += [(f"drawpoint {w}", psd.passing(psds[w, "drawpoint"])) for w in windows]
chain += [(f"{stage.replace('_', ' ')} {last}", psd.passing(psds[last, stage])) for stage in circuit]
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
