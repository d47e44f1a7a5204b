"""Draw the settled sector by the schedule (LIGGGHTS): sampled frames and the drawn elements."""

from cavefrag.cave.jobs import draw_job
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import Launch

log = log_to(snakemake.log[0])
draw_job(
    snakemake.params.settle,
    snakemake.params.draw,
    snakemake.params.config_hash,
    snakemake.input.restart,
    snakemake.output.summary,
    snakemake.log[0],
    Launch.of(snakemake.threads, snakemake.resources),
    log,
)
