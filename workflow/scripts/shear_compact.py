"""Compaction of one shear-cell sample to σ_N (LIGGGHTS); writes the restart the shear run resumes."""

from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import Launch
from cavefrag.shear_cell.jobs import shear_compact

log = log_to(snakemake.log[0])
shear_compact(
    snakemake.params.dem,
    snakemake.wildcards.sigma,
    snakemake.output.restart,
    snakemake.output.summary,
    Launch.of(snakemake.threads, snakemake.resources),
    log,
)
