"""Draw the settled sector by the schedule (LIGGGHTS): sampled frames and the drawn elements."""

from pathlib import Path

from cavefrag.cave.runs import run_draw
from cavefrag.cave.setup import CaveSetup
from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import job_launch, mpi_launcher

log = log_to(snakemake.log[0])
setup = CaveSetup.from_config(snakemake.params.settle, snakemake.params.draw)
workdir = Path(snakemake.output.summary).parent
log.info(
    "drawing %.3g months at %s kg/month per drawpoint, %d steps per event, a frame every %d events",
    setup.draw_months,
    ", ".join(f"{r:.4g}" for r in setup.rates_kg_per_month),
    setup.event_steps,
    setup.sample_every_events,
)
ranks, launcher = job_launch(
    snakemake.threads,
    snakemake.resources.get("tasks"),
    snakemake.resources.get("mpi"),
    keyed=("cave.dem.ranks", snakemake.params.settle["cave"]["dem"]["ranks"]),
)
log.info("LIGGGHTS on %d MPI rank(s) (launcher %s)", ranks, launcher)
with mpi_launcher(launcher):
    summary = run_draw(
        setup,
        Path(snakemake.input.restart).parent,
        workdir,
        Path(snakemake.log[0]).with_suffix(".liggghts.log"),
        ranks=ranks,
    )
summary["config_hash"] = snakemake.params.config_hash  # a hang-up raised HangUpError in run_draw
log.info(
    "drew %.4g kg in %d events (%.0f s, %.3g atom-steps/s)",
    summary["drawn_kg_liggghts"],
    summary["events"],
    summary["wall_time_s"],
    summary["atom_steps_per_s"],
)
write_json(snakemake.output.summary, summary)
