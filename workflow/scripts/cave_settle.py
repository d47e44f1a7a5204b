"""Fill and settle the cave sector (LIGGGHTS); the restart is what every draw of this sector resumes."""

from cavefrag.cave.jobs import settle_job
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import Launch

log = log_to(snakemake.log[0])
settle_job(
    snakemake.params.settle,
    snakemake.params.config_hash,
    snakemake.output.restart,
    snakemake.output.summary,
    snakemake.log[0],
    Launch.of(snakemake.threads, snakemake.resources),
    log,
)
