"""What each cave DEM rule does, given its inputs, params and outputs: the settle (``cave_settle``), the
draw (``cave_draw``) and the isolated-draw calibration (``cave_imz``) in LIGGGHTS (:mod:`cavefrag.cave.runs`),
with their log lines and the JSON each writes. The workflow scripts only hand these functions the rule's
files, params, threads and resources; the rules that read a finished draw are in
:mod:`cavefrag.cave.draw_jobs`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from cavefrag.cave.deck import fill_count
from cavefrag.cave.isolated_draw import measure, read_frames
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.core.files import write_json
from cavefrag.liggghts.runner import Launch, mpi_launcher

RANKS_KEY = "cave.dem.ranks"
"""The config key the cave DEM runs are keyed by for their MPI ranks."""
MEASURED_FOLDERS = ("frames", "energy", "drawn", "top_up")
"""The calibration's dump folders, emptied once its frames are measured (only the result is kept)."""


def liggghts_log_path(log_path: str | Path) -> Path:
    """LIGGGHTS's own log beside the rule's log: ``settle.log`` → ``settle.liggghts.log``."""
    return Path(log_path).with_suffix(".liggghts.log")


def log_sector(log: logging.Logger, setup: CaveSetup) -> None:
    """The sector, its fill and its settle; a warning when the DEM's drawbell opening was widened."""
    g = setup.geometry
    log.info(
        "sector %d x %d drawpoints, %.0f m column, a fill of %d elements of R = %.2f m, dt = %.3g s, "
        "%d settle steps",
        g.drawpoints_x,
        g.drawpoints_y,
        g.column_height_m,
        fill_count(setup),
        setup.element_radius_m,
        setup.timestep_s,
        setup.settle_steps,
    )
    if g.opening_m > setup.mine_opening_m:
        log.warning(
            "DEM drawbell opening widened from %.2f m to %.2f m (3 largest-element diameters): material "
            "elements arch over a narrower opening",
            setup.mine_opening_m,
            g.opening_m,
        )


def log_settled(log: logging.Logger, state: Mapping[str, Any]) -> None:
    """The settled column (:func:`cavefrag.cave.runs.run_settle`'s state): elements, stresses, rest."""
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


def settle_job(
    settle: Mapping[str, Any],
    config_hash: str,
    restart: str | Path,
    summary: str | Path,
    log_path: str | Path,
    launch: Launch,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``cave_settle``: fill and settle the sector in the folder of ``restart`` (which the run
    writes), log it and write its rest state with ``config_hash`` to ``summary``; returns that state.

    ``settle`` is the rule's settle params; LIGGGHTS logs beside ``log_path`` (:func:`liggghts_log_path`).
    """
    setup = CaveSetup.from_config(settle)
    log_sector(log, setup)
    ranks, launcher = launch.keyed_by(RANKS_KEY, settle["cave"]["dem"]["ranks"], log)
    with mpi_launcher(launcher):
        state = run_settle(setup, Path(restart).parent, liggghts_log_path(log_path), ranks=ranks)
    state["config_hash"] = config_hash
    log_settled(log, state)
    write_json(summary, state)
    return state


def draw_job(
    settle: Mapping[str, Any],
    draw: Mapping[str, Any],
    config_hash: str,
    restart: str | Path,
    summary: str | Path,
    log_path: str | Path,
    launch: Launch,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``cave_draw``: draw the sector settled beside ``restart`` by the schedule, in the folder of
    ``summary`` (frames, drawn elements), and write the draw's summary with ``config_hash`` there.

    A hang-up raises :class:`cavefrag.cave.runs.HangUpError` before anything is written."""
    setup = CaveSetup.from_config(settle, draw)
    log.info(
        "drawing %.3g months by %s (mean %s kg/month a drawpoint), %d steps an event, a frame every %d "
        "events",
        setup.draw_months,
        setup.schedule.source,
        ", ".join(f"{r:.4g}" for r in setup.schedule.mean_rates_kg_per_month),
        setup.event_steps,
        setup.sample_every_events,
    )
    ranks, launcher = launch.keyed_by(RANKS_KEY, settle["cave"]["dem"]["ranks"], log)
    with mpi_launcher(launcher):
        record = run_draw(
            setup, Path(restart).parent, Path(summary).parent, liggghts_log_path(log_path), ranks=ranks
        )
    record["config_hash"] = config_hash
    log.info(
        "drew %.4g kg in %d events (%.0f s, %.3g atom-steps/s)",
        record["drawn_kg_liggghts"],
        record["events"],
        record["wall_time_s"],
        record["atom_steps_per_s"],
    )
    write_json(summary, record)
    return record


def calibration_record(
    measured: Mapping[str, Any],
    setup: CaveSetup,
    settled: Mapping[str, Any],
    drawn: Mapping[str, Any],
    config_hash: str,
) -> dict[str, Any]:
    """``calibration.json``: :func:`cavefrag.cave.isolated_draw.measure`'s result, then the run's key,
    elements, mass and events drawn, settle + draw wall time and the sector's side, opening and R."""
    return {
        **measured,
        "config_hash": config_hash,
        "elements": settled["elements"],
        "drawn_kg": drawn["drawn_kg_liggghts"],
        "events": drawn["events"],
        "settle_and_draw_wall_s": settled.get("wall_time_s", 0.0) + drawn["wall_time_s"],
        "side_m": setup.geometry.length_x_m,
        "opening_m": setup.geometry.opening_m,
        "element_radius_m": setup.element_radius_m,
    }


def clear_measured_frames(workdir: str | Path) -> None:
    """Delete the files in the calibration's :data:`MEASURED_FOLDERS` (the folders stay)."""
    for folder in MEASURED_FOLDERS:
        for path in (Path(workdir) / folder).glob("*"):
            path.unlink()


def imz_job(
    isolated: Mapping[str, Mapping[str, Any]],
    config_hash: str,
    calibration: str | Path,
    log_path: str | Path,
    launch: Launch,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``cave_imz``: settle and draw the isolated-draw sector (``isolated`` = its ``settle`` and
    ``draw`` params, :func:`cavefrag.cave.isolated_draw.isolated_draw_params`) in the folder of
    ``calibration``, measure its IMZ width, write :func:`calibration_record` there and delete the
    measured frames (:func:`clear_measured_frames`); returns the record."""
    setup = CaveSetup.from_config(isolated["settle"], isolated["draw"])
    workdir = Path(calibration).parent
    ranks, launcher = launch.keyed_by(RANKS_KEY, isolated["settle"]["cave"]["dem"]["ranks"])
    log.info(
        "isolated draw: one drawpoint in a walled %.0f m sector, %.0f m column, R = %.2f m, opening %.2f m, "
        "%.3g months at %.4g kg/month, on %d MPI rank(s)",
        setup.geometry.length_x_m,
        setup.geometry.column_height_m,
        setup.element_radius_m,
        setup.geometry.opening_m,
        setup.draw_months,
        setup.schedule.mean_rates_kg_per_month[0],
        ranks,
    )
    liggghts_log = liggghts_log_path(log_path)
    with mpi_launcher(launcher):
        settled = run_settle(setup, workdir, liggghts_log.with_name("settle.liggghts.log"), ranks=ranks)
        log.info("settled %d elements", settled["elements"])
        drawn = run_draw(setup, workdir, workdir, liggghts_log, ranks=ranks)
    log.info(
        "drew %.4g kg in %d events (%.0f s)",
        drawn["drawn_kg_liggghts"],
        drawn["events"],
        drawn["wall_time_s"],
    )
    measured = measure(setup, *read_frames(workdir, setup))
    record = calibration_record(measured, setup, settled, drawn, config_hash)
    log.info(
        "B = %.3g m (± %.2g m over %d sub-windows), H0 = %.3g m above the apex, R² %.3f over %d heights",
        record["b_m"],
        record["b_block_se_m"],
        len(record["b_blocks_m"]),
        record["h0_m"],
        record["r2"],
        record["heights_fitted"],
    )
    write_json(calibration, record)
    clear_measured_frames(workdir)
    return record
