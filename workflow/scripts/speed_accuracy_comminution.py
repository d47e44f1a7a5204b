"""Comminution speed against accuracy on this mine's cave histories: the sieve ratio and energy bins
against the finest grid and one product per element; the table (CSV) and the chart."""

from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.rule_params import hybrid_config
from cavefrag.studies.jobs import speed_accuracy_comminution

log = log_to(snakemake.log[0])
speed_accuracy_comminution(
    hybrid_config(snakemake.params.mine, snakemake.params.ore, snakemake.params.cave),
    snakemake.input.primary,
    snakemake.input.histories,
    snakemake.input.draw_log,
    snakemake.input.get("xi_b"),
    snakemake.params.size_classes,
    snakemake.params.primary_psd,
    snakemake.params.knob_values,
    snakemake.params.budget,
    snakemake.output,
    log,
)
