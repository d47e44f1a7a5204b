"""Isolated-draw calibration of the cave DEM (LIGGGHTS): settle, draw and measure the IMZ width."""

from pathlib import Path

from cavefrag.cave.isolated_draw import measure, read_frames
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import job_launch, mpi_launcher

log = log_to(snakemake.log[0])
params = snakemake.params.isolated
setup = CaveSetup.from_config(params["settle"], params["draw"])
workdir = Path(snakemake.output.calibration).parent
ranks, launcher = job_launch(
    snakemake.threads,
    snakemake.resources.get("tasks"),
    snakemake.resources.get("mpi"),
    keyed=("cave.dem.ranks", params["settle"]["cave"]["dem"]["ranks"]),
)
log.info(
    "isolated draw: one drawpoint in a walled %.0f m sector, %.0f m column, R = %.2f m, opening %.2f m, "
    "%.3g months at %.4g kg/month, on %d MPI rank(s)",
    setup.geometry.length_x_m,
    setup.geometry.column_height_m,
    setup.element_radius_m,
    setup.geometry.opening_m,
    setup.draw_months,
    setup.rates_kg_per_month[0],
    ranks,
)
liggghts_log = Path(snakemake.log[0]).with_suffix(".liggghts.log")
with mpi_launcher(launcher):
    settled = run_settle(setup, workdir, liggghts_log.with_name("settle.liggghts.log"), ranks=ranks)
    log.info("settled %d elements", settled["elements"])
    drawn = run_draw(setup, workdir, workdir, liggghts_log, ranks=ranks)
log.info(
    "drew %.4g kg in %d events (%.0f s)", drawn["drawn_kg_liggghts"], drawn["events"], drawn["wall_time_s"]
)
calibration = measure(setup, *read_frames(workdir, setup))
calibration.update(
    config_hash=snakemake.params.config_hash,
    elements=settled["elements"],
    drawn_kg=drawn["drawn_kg_liggghts"],
    events=drawn["events"],
    settle_and_draw_wall_s=settled.get("wall_time_s", 0.0) + drawn["wall_time_s"],
    side_m=setup.geometry.length_x_m,
    opening_m=setup.geometry.opening_m,
    element_radius_m=setup.element_radius_m,
)
log.info(
    "B = %.3g m (± %.2g m over %d sub-windows), H0 = %.3g m above the apex, R² %.3f over %d heights",
    calibration["b_m"],
    calibration["b_block_se_m"],
    len(calibration["b_blocks_m"]),
    calibration["h0_m"],
    calibration["r2"],
    calibration["heights_fitted"],
)
write_json(snakemake.output.calibration, calibration)
for folder in ("frames", "energy", "drawn", "top_up"):  # the frames are measured: keep only the result
    for path in (workdir / folder).glob("*"):
        path.unlink()
