"""Hybrid cave stages from the DEM: every drawn element's product, blended per window and drawpoint."""

from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.jobs import cave_hybrid
from cavefrag.hybrid.rule_params import hybrid_config

log = log_to(snakemake.log[0])
cave_hybrid(
    hybrid_config(snakemake.params.mine, snakemake.params.ore, snakemake.params.cave),
    snakemake.input.primary,
    snakemake.input.histories,
    snakemake.input.draw_log,
    snakemake.input.get("xi_b"),
    snakemake.output,
    log,
)
