"""Back-analysis of ξ against measured drawpoint PSDs (paper §4.1, Fig. 6): the joint grid posterior
of ξ and the inputs in measured.fit_with (docs/backanalysis.md), and beside it the least-squares fit
of ξ alone on passing that it replaced (for comparison only)."""

from cavefrag.charts.backanalysis import xi_posterior_chart
from cavefrag.core.logsetup import log_to
from cavefrag.studies.jobs import xi_backanalysis
from cavefrag.studies.uncertainty.study import model_config

log = log_to(snakemake.log[0])
fit = xi_backanalysis(
    model_config(snakemake.params),
    snakemake.params.windows,
    snakemake.input.histories,
    snakemake.input.draw_log,
    snakemake.input.measured,
    snakemake.params.measured_windows,
    snakemake.params.bounds,
    snakemake.params.fit_with,
    snakemake.params.synthetic,
    snakemake.output.fit,
    log,
    xi_b_json=snakemake.input.get("xi_b"),
)
xi_posterior_chart(fit, snakemake.output.chart)
