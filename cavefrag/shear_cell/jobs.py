"""The shear cell's workflow jobs: compaction and shear runs of LIGGGHTS, and the attrition fits of
both studies (``workflow/scripts/shear_compact.py``, ``shear_run.py``, ``attrition_fits.py``; paper
§3, design.md §6).

Plain arguments: paths, the rule's param sections, the job's threads and resources, a logger; a
rule's named outputs are any mapping of name → path (Snakemake's ``snakemake.output`` is one).
"""

from __future__ import annotations

import json
import logging
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from cavefrag.core.files import file_record, write_json
from cavefrag.liggghts.history import write_history
from cavefrag.liggghts.runner import Launch, mpi_launcher
from cavefrag.shear_cell import lab
from cavefrag.shear_cell.breakage_calibration import LabMaterial
from cavefrag.shear_cell.history import history_datasets
from cavefrag.shear_cell.runs import (
    SERVO_TOLERANCE,
    check_shear_run,
    read_shear_run,
    run_compaction,
    run_shear,
    servo_error,
)
from cavefrag.shear_cell.setup import ShearCellSetup
from cavefrag.shear_cell.study import StudyRun, fit_table, xi_b_summary

# How the history's slip work was estimated (attributes of history.h5; cavefrag.shear_cell.slipwork)
SLIP_SPLIT = "half of each contact's slip work to each particle"
SLIP_ESTIMATOR = "force-step state (half-step velocities); slip rate = h_hat.v_t - d(mu|F_n|/K_t)/dt"


def launch(dem: Mapping[str, Any], job: Launch, log: logging.Logger) -> tuple[int, str]:
    """MPI ranks and launcher of a shear-cell DEM job (:meth:`~cavefrag.liggghts.runner.Launch.keyed_by`
    ``shear_cell.ranks`` of ``dem``), logged."""
    return job.keyed_by("shear_cell.ranks", dem["shear_cell"]["ranks"], log)


def shear_compact(
    dem: Mapping[str, Any],
    sigma: str | float,
    restart: str | Path,
    summary_json: str | Path,
    job: Launch,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``shear_compact``: compact one sample to σ_N = ``sigma`` (Pa) with LIGGGHTS in the folder
    of ``restart`` (the restart the shear run resumes); writes and returns its summary."""
    setup = ShearCellSetup.from_config(dem)
    sigma_n_pa = float(sigma)
    workdir = Path(restart).parent
    log.info(
        "compacting %d particles at sigma_N = %.0f Pa, dt = %.3g s",
        setup.particles,
        sigma_n_pa,
        setup.timestep_s,
    )
    ranks, launcher = launch(dem, job, log)
    with mpi_launcher(launcher):
        summary = run_compaction(setup, sigma_n_pa, workdir, workdir / "compact.liggghts.log", ranks=ranks)
    log.info("compacted: %s", summary)
    write_json(summary_json, summary)
    return summary


def shear_run(
    dem: Mapping[str, Any],
    sigma: str | float,
    restart: str | Path,
    compact_json: str | Path,
    outputs: Mapping[str, str | Path],
    config_hash: str,
    job: Launch,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``shear_run``: shear the compacted sample (``restart``, its ``compact_json`` summary) at
    σ_N = ``sigma`` (Pa), estimate the slip work and write the HDF5 history (output ``history``) and
    the run's summary (``summary``, returned); the dumps are removed.

    Refuses a run whose servo held σ_N more than :data:`~cavefrag.shear_cell.runs.SERVO_TOLERANCE`
    off, whose energy does not balance or that stopped short of its strain
    (:func:`~cavefrag.shear_cell.runs.check_shear_run`)."""
    setup = ShearCellSetup.from_config(dem)
    sigma_n_pa = float(sigma)
    compact = json.loads(Path(compact_json).read_text())
    workdir = Path(restart).parent
    ranks, launcher = launch(dem, job, log)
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
        "slip_split": SLIP_SPLIT,
        "slip_estimator": SLIP_ESTIMATOR,
        "start_step": compact["restart_step"],
    }
    write_history(outputs["history"], history_datasets(history), attrs, config_hash)
    summary = {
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
    }
    write_json(outputs["summary"], summary)
    shutil.rmtree(
        workdir / "post", ignore_errors=True
    )  # the dumps are large; the history keeps what is needed
    return summary


def study_plan(studies: Mapping[str, Any]) -> list[tuple[str, float, float]]:
    """(study, ξ, σ_N) of every fit of the two studies (``shear_cell.study_xi``, ``study_stress``):
    study 1 every ξ at one σ_N, study 2 one ξ at every σ_N."""
    plan = [("xi", float(xi), float(studies["study_xi"]["sigma_n_pa"])) for xi in studies["study_xi"]["xi"]]
    plan += [
        ("stress", float(studies["study_stress"]["xi"]), float(s))
        for s in studies["study_stress"]["sigma_n_pa"]
    ]
    return plan


def attrition_fits(
    histories: Sequence[str | Path],
    lab_csv: str | Path,
    studies: Mapping[str, Any],
    normalisation: str,
    lab_material: Mapping[str, Any],
    ore: Mapping[str, Any],
    config_hash: str,
    outputs: Mapping[str, str | Path],
    log: logging.Logger,
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, Any]]:
    """Rule ``attrition_fits``: law (3) + eq. (4) fitted to every run of both studies (paper §3.3),
    ω̂ and ξ_B, the cave's ξ_B through the lab material's breakage (``lab_material``, the ``ore``'s
    t-family) against the laboratory curve ``lab_csv``.

    Writes outputs ``fits`` and ``curves`` (:func:`~cavefrag.shear_cell.study.fit_table`) and
    ``xi_b`` (:func:`~cavefrag.shear_cell.study.xi_b_summary`); returns the three. Logs the fits and
    warns of every fit flagged other than ``ok``."""
    runs = {}
    for path in histories:
        run = StudyRun.read(path, expected_hash=config_hash)
        runs[run.sigma_n_pa] = run
    fits, curves = fit_table(runs, study_plan(studies), normalisation)
    lab_strain, lab_fraction = lab.read_lab_data(lab_csv)
    material = LabMaterial.from_config(lab_material, ore)
    lab_sigma = float(studies["study_xi"]["sigma_n_pa"])
    summary = xi_b_summary(fits, runs, lab_strain, lab_fraction, lab_sigma, material)
    calibration = summary["breakage_calibration"]
    log.info(
        "xi_B through the breakage model (lab material A = %g %%, b = %g t/kWh, %s): %.4g +- %.2g (%s)",
        material.breakage.a_pct, material.breakage.b_t_per_kwh, material.source,
        calibration["xi_b"], calibration["xi_b_se"], calibration["flag"],
    )  # fmt: skip
    summary["lab"]["csv"] = file_record(lab_csv)
    log.info("fits:\n%s", fits.to_string())
    for _, row in fits[fits.fit_flag != "ok"].iterrows():  # the fits table carries the flag (fit_flag)
        log.warning(
            "%s study, xi = %g, sigma_N = %g Pa: fit flagged %s "
            "(decay at end %.3g, relative rms vs work %.3g)",
            row.study, row.xi, row.sigma_n_pa, row.fit_flag, row.decay_at_end, row.relative_rms_vs_work,
        )  # fmt: skip
    fits.to_csv(outputs["fits"], index=False)
    curves.to_csv(outputs["curves"], index=False)
    write_json(outputs["xi_b"], summary)
    return fits, curves, summary


__all__ = ["attrition_fits", "launch", "shear_compact", "shear_run", "study_plan"]
