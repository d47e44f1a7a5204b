"""Shear run from the compacted restart, slip-work estimation, HDF5 history; the dumps are removed."""

from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import Launch
from cavefrag.shear_cell.jobs import shear_run

log = log_to(snakemake.log[0])
shear_run(
    snakemake.params.dem,
    snakemake.wildcards.sigma,
    snakemake.input.restart,
    snakemake.input.summary,
    snakemake.output,
    snakemake.params.config_hash,
    Launch.of(snakemake.threads, snakemake.resources),
    log,
)
