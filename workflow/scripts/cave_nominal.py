"""`cave.loading: nominal` quick look: one nominal path for all ore (not the hybrid method), every window."""

from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.jobs import cave_nominal
from cavefrag.hybrid.rule_params import hybrid_config

log = log_to(snakemake.log[0])
cave_nominal(
    hybrid_config(snakemake.params.mine, snakemake.params.ore, snakemake.params.cave),
    snakemake.input.primary,
    snakemake.params.windows,
    snakemake.output,
    log,
)
