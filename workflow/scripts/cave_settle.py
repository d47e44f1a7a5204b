"""Fill and settle the cave sector (LIGGGHTS); the restart is what every draw of this sector resumes."""

from pathlib import Path

from cavefrag.cave.deck import fill_count
from cavefrag.cave.runs import run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import job_launch, mpi_launcher

log = log_to(snakemake.log[0])
setup = CaveSetup.from_config(snakemake.params.settle)
workdir = Path(snakemake.output.restart).parent
log.info(
    "sector %d x %d drawpoints, %.0f m column, a fill of %d elements of R = %.2f m, dt = %.3g s, "
    "%d settle steps",
    setup.geometry.drawpoints_x,
    setup.geometry.drawpoints_y,
    setup.geometry.column_height_m,
    fill_count(setup),
    setup.element_radius_m,
    setup.timestep_s,
    setup.settle_steps,
)
if setup.geometry.opening_m > setup.mine_opening_m:
    log.warning(
        "DEM drawbell opening widened from %.2f m to %.2f m (3 largest-element diameters): material "
        "elements arch over a narrower opening",
        setup.mine_opening_m,
        setup.geometry.opening_m,
    )
ranks, launcher = job_launch(
    snakemake.threads,
    snakemake.resources.get("tasks"),
    snakemake.resources.get("mpi"),
    keyed=("cave.dem.ranks", snakemake.params.settle["cave"]["dem"]["ranks"]),
)
log.info("LIGGGHTS on %d MPI rank(s) (launcher %s)", ranks, launcher)
with mpi_launcher(launcher):
    state = run_settle(setup, workdir, Path(snakemake.log[0]).with_suffix(".liggghts.log"), ranks=ranks)
state["config_hash"] = snakemake.params.config_hash
log.info(
    "settled: %d elements (%d topped up in %d layers, %d above the column top removed), base stress "
    "%.4g Pa, overburden %.4g Pa (walls carry %.1f %%), KE %.3g m g H",
    state["elements"],
    state["elements"] - state["fill_elements"] + state["trimmed_elements"],
    state["top_up_layers"],
    state["trimmed_elements"],
    state["base_stress_pa"],
    state["overburden_pa"],
    100.0 * state["wall_share"],
    state["kinetic_energy_ratio"],
)
write_json(snakemake.output.summary, state)
