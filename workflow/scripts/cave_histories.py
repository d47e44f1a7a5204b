"""Element histories of a draw (HDF5, streamed frame by frame) and the draw log (CSV)."""

from cavefrag.cave.draw_jobs import histories_job
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
histories_job(
    snakemake.params.settle,
    snakemake.params.draw,
    snakemake.params.zones,
    snakemake.params.config_hash,
    snakemake.input.draw,
    snakemake.output.histories,
    snakemake.output.draw_log,
    snakemake.output.summary,
    log,
)
