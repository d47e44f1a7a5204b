"""Fig.-6-like chart: primary PSD, each window's drawpoint PSD, measured sieving and the ξ = 1 curves."""

from cavefrag.charts.drawpoint_vs_time import drawpoint_vs_time_job
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
drawpoint_vs_time_job(
    snakemake.input.primary,
    snakemake.input.drawpoint,
    snakemake.input.xi1,
    snakemake.input.measured,
    snakemake.input.get("bands"),
    windows=snakemake.params.windows,
    measured_windows=snakemake.params.measured_windows,
    band_samples=snakemake.params.band_samples,
    description=snakemake.params.description,
    chart=snakemake.output.chart,
    log=log,
)
