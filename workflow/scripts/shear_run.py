"""Shear run from the compacted restart, slip-work estimation, HDF5 history; the dumps are removed."""

import json
import shutil
from pathlib import Path

from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.history import write_history
from cavefrag.liggghts.runner import job_launch, mpi_launcher
from cavefrag.shear_cell.history import history_datasets
from cavefrag.shear_cell.runs import SERVO_TOLERANCE, check_shear_run, read_shear_run, run_shear, servo_error
from cavefrag.shear_cell.setup import ShearCellSetup

log = log_to(snakemake.log[0])
setup = ShearCellSetup.from_config(snakemake.params.dem)
sigma_n_pa = float(snakemake.wildcards.sigma)
compact = json.loads(Path(snakemake.input.summary).read_text())
workdir = Path(snakemake.input.restart).parent
ranks, launcher = job_launch(
    snakemake.threads,
    snakemake.resources.get("tasks"),
    snakemake.resources.get("mpi"),
    keyed=("shear_cell.ranks", snakemake.params.dem["shear_cell"]["ranks"]),
)
log.info("LIGGGHTS on %d MPI rank(s) (launcher %s)", ranks, launcher)
with mpi_launcher(launcher):
    result = run_shear(
        setup, sigma_n_pa, compact["gap_m"], workdir, workdir / "shear.liggghts.log", ranks=ranks
    )
log.info(
    "shear run: %d steps in %.1f s (%.3g atom-steps/s)",
    result.steps,
    result.wall_time_s,
    result.atom_steps_per_s,
)
history = read_shear_run(setup, workdir, compact["restart_step"])
error = servo_error(history, sigma_n_pa)
if error > SERVO_TOLERANCE:
    raise ValueError(
        f"servo held mean sigma_N {history.sigma_n_pa.mean():.1f} Pa, {error:.1%} off {sigma_n_pa:.1f} Pa"
    )
balance = check_shear_run(history, setup)  # energy balance and strain reached, or refused
log.info("energy balance: %s", balance)
attrs = {
    "sigma_n_target_pa": sigma_n_pa,
    "kn_n_per_m": setup.kn_n_per_m,
    "kt_n_per_m": setup.kt_n_per_m,
    "friction": setup.friction,
    "contact_model": setup.contact_model,
    "timestep_s": setup.timestep_s,
    "sample_every_steps": setup.sample_every_steps,
    "gravity_work_j": history.gravity_work_j,
    "slip_split": "half of each contact's slip work to each particle",
    "slip_estimator": "force-step state (half-step velocities); slip rate = h_hat.v_t - d(mu|F_n|/K_t)/dt",
    "start_step": compact["restart_step"],
}
write_history(snakemake.output.history, history_datasets(history), attrs, snakemake.params.config_hash)
write_json(
    snakemake.output.summary,
    {
        "sigma_n_target_pa": sigma_n_pa,
        "sigma_n_mean_pa": float(history.sigma_n_pa.mean()),
        "servo_error": error,
        "tau_over_sigma": float(history.tau_pa.mean() / history.sigma_n_pa.mean()) * -1.0,
        "strain_max": float(history.strain[-1]),
        "samples": int(history.step.size),
        "particles": int(history.particle_id.size),
        "steps": result.steps,
        "wall_time_s": result.wall_time_s,
        "atom_steps_per_s": result.atom_steps_per_s,
        "energy_balance": balance,
    },
)
shutil.rmtree(workdir / "post", ignore_errors=True)  # the dumps are large; the history keeps what is needed
