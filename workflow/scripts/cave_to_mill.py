"""Fig.-7-like chart (primary → drawpoint windows → each device → SAG feed) and the per-window summary."""

from cavefrag.charts.psd import cave_to_mill_chart
from cavefrag.core.logsetup import log_to
from cavefrag.studies.cave_to_mill import cave_to_mill

log = log_to(snakemake.log[0])
chain = cave_to_mill(
    snakemake.input.primary,
    snakemake.input.stages,
    snakemake.params.windows,
    snakemake.params.stages,
    snakemake.params.oversize_m,
    snakemake.params.loading,
    snakemake.params.ore,
    snakemake.params.devices,
    snakemake.params.description,
    snakemake.params.band_samples,
    snakemake.output.summary,
    log,
    batches_csv=snakemake.input.get("batches"),
    resolution_json=snakemake.input.get("resolution"),
    bands_csv=snakemake.input.get("bands"),
    measured_sag_feed=snakemake.input.measured_sag_feed,
)
cave_to_mill_chart(chain, snakemake.output.chart)
