"""Isolated-draw calibration of the cave DEM (LIGGGHTS): settle, draw and measure the IMZ width."""

from cavefrag.cave.jobs import imz_job
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import Launch

log = log_to(snakemake.log[0])
imz_job(
    snakemake.params.isolated,
    snakemake.params.config_hash,
    snakemake.output.calibration,
    snakemake.log[0],
    Launch.of(snakemake.threads, snakemake.resources),
    log,
)
