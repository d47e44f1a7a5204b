"""Per-drawpoint, per-period forecast (issue 20) from the hybrid outputs, its SAG-feed forecast, charts."""

from cavefrag.charts.forecast import forecast_charts
from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.forecast_job import forecast_job

log = log_to(snakemake.log[0])
params = dict(snakemake.params.items())
forecast_job(
    snakemake.input.drawpoint_psds,
    snakemake.input.drawn,
    snakemake.input.draw_log,
    snakemake.input.sag_feed,
    snakemake.input.bands or None,
    params,
    snakemake.output,
    log,
)
forecast_charts(
    snakemake.output.drawpoints,
    snakemake.input.drawpoint_psds,
    heatmap=snakemake.output.heatmap,
    psds=snakemake.output.psds,
    description=params["description"],
    log=log,
)
