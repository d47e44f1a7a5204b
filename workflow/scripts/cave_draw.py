"""Draw the settled sector by the schedule (LIGGGHTS): sampled frames and the drawn elements."""

from pathlib import Path

from cavefrag.cave.runs import run_draw
from cavefrag.cave.setup import CaveSetup
from cavefrag.logsetup import log_to
from cavefrag.tables import write_json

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
summary = run_draw(
    setup,
    Path(snakemake.input.restart).parent,
    workdir,
    Path(snakemake.log[0]).with_suffix(".liggghts.log"),
    ranks=snakemake.threads,
)
summary["config_hash"] = snakemake.params.config_hash
if summary["slowest_month"] < setup.draw_months:
    raise RuntimeError(
        f"the draw stopped after {summary['events']} events with the slowest drawpoint at month "
        f"{summary['slowest_month']:.3g} of {setup.draw_months:g}: a drawpoint hung up (empty extraction "
        "zone); widen cave.sector.opening_m or use smaller elements"
    )
log.info(
    "drew %.4g kg in %d events (%.0f s, %.3g atom-steps/s)",
    summary["drawn_kg_liggghts"],
    summary["events"],
    summary["wall_time_s"],
    summary["atom_steps_per_s"],
)
write_json(snakemake.output.summary, summary)
