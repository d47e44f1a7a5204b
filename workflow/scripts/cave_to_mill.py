"""Cave-to-mill chart and the per-stage summary (P50, P80, % below 1 mm)."""

from cavefrag.comminution.psd import summary_statistics
from cavefrag.logsetup import log_to
from cavefrag.plots import cave_to_mill_chart
from cavefrag.tables import read_psd_csv, write_json

log = log_to(snakemake.log[0])
stages = [
    (name, *read_psd_csv(path))
    for name, path in zip(snakemake.params.stages, snakemake.input.stages, strict=True)
]
summary = {name: summary_statistics(grid, retained) for name, grid, retained in stages}
summary["sag_feed"] = {"stage": stages[-1][0], **summary[stages[-1][0]]}
write_json(snakemake.output.summary, summary)
cave_to_mill_chart(stages, snakemake.output.chart, title=snakemake.params.description)
log.info("charted %d stages", len(stages))
