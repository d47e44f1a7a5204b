"""Uncertainty bands and Sobol sensitivity of the forecasts, the DEM element histories fixed."""

from cavefrag.charts.sensitivity import sensitivity_chart
from cavefrag.core.logsetup import log_to
from cavefrag.studies.jobs import uncertainty
from cavefrag.studies.uncertainty.study import model_config

log = log_to(snakemake.log[0])
run = uncertainty(
    model_config(snakemake.params),
    snakemake.params.windows,
    snakemake.input.deterministic,
    snakemake.params.deterministic_stages,
    snakemake.params.description,
    snakemake.output,
    log,
    histories=snakemake.input.get("histories"),
    draw_log=snakemake.input.get("draw_log"),
    xi_b_json=snakemake.input.get("xi_b"),
    backanalysis_json=snakemake.input.get("xi_backanalysis"),
)
sensitivity_chart(run.sensitivity, snakemake.output.chart, title=run.chart_title)
