"""Cave-sector runs in LIGGGHTS (docs/design.md §7): settle the column, then draw it by the schedule.

``run_settle`` builds the meshes, fills the sector, settles it and checks that it is at rest (the deck
adds damped + undamped quarters, up to ``SETTLE_EXTENSIONS``, while the column still moves): at the
end of the settle the kinetic energy must be below ``KE_TOLERANCE`` of the column's
potential energy scale m g H and the base force must not drift by more than ``BASE_DRIFT``; the
base force plus the side walls' share must carry the weight within ``FORCE_BALANCE``. The draw
resumes from the restart, so a schedule change does not repeat the fill.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from cavefrag.cave import geometry as geo
from cavefrag.cave.deck import (
    DRAW_FILES,
    KE_TOLERANCE,
    MESH_FILES,
    SETTLE_FILES,
    TEMPLATE,
    box_top_m,
    deck_values,
    fill_count,
    write_element_files,
)
from cavefrag.cave.draw_log import read_draw_log
from cavefrag.cave.energy import meter_for
from cavefrag.cave.packing import DRAW_STREAM, SETTLE_STREAM
from cavefrag.cave.progress import DrawProgress, is_progress_line
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.work_table import WORK_TABLE, write_work_table
from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from cavefrag.core.progress import ThermoProgress
from cavefrag.liggghts.ave_time import read_ave_time
from cavefrag.liggghts.decks import render_template, write_deck
from cavefrag.liggghts.meshes import write_stl
from cavefrag.liggghts.runner import run_liggghts

BASE_DRIFT = 0.02
"""At rest: the base force changes by less than this fraction over the last quarter of the settle."""
FORCE_BALANCE = 0.05
"""At rest: base + wall vertical forces equal the weight within this fraction."""


class SettleError(ValueError):
    """The settled column is not at rest (kinetic energy or base force still changing)."""


class HangUpError(RuntimeError):
    """The draw ended (``max_events`` reached) before every drawpoint reached the final month: a
    drawpoint hung up. ``summary`` is the draw's summary, with ``drawpoint_months``."""

    def __init__(self, message: str, summary: dict) -> None:
        super().__init__(message)
        self.summary = summary


def write_meshes(setup: CaveSetup, workdir: Path) -> dict[str, float]:
    """Floor (drawbells), gates and side walls as STL under ``workdir/meshes``; returns areas (m²)."""
    floor = geo.drawbell_floor(setup.geometry, setup.radius_large_m)
    gates = geo.gates(setup.geometry)
    walls = geo.side_walls(setup.geometry, box_top_m(setup))  # the loose fill stands above the column
    for name, mesh in (("floor_mesh", floor), ("gate_mesh", gates), ("wall_mesh", walls)):
        write_stl(workdir / SETTLE_FILES[name], *mesh)
    return {
        "floor_projected_m2": geo.horizontal_projected_area_m2(floor),
        "gates_m2": geo.horizontal_projected_area_m2(gates),
    }


def settle_state(rows: np.ndarray, setup: CaveSetup) -> dict[str, float]:
    """Rest checks from the settle log rows (step, KE, weight, base F_z, wall F_z)."""
    window = rows[rows[:, 0] >= rows[-1, 0] - 0.25 * (rows[-1, 0] - rows[0, 0])]
    step, ke, weight, base, wall = rows[-1]
    height = setup.geometry.top_m
    base_window = -window[:, 3]
    return {
        "kinetic_energy_j": float(ke),
        "kinetic_energy_ratio": float(ke / (weight * height)),
        "weight_n": float(weight),
        "base_force_n": float(-base),
        "wall_force_n": float(-wall),
        "base_drift": float(np.ptp(base_window) / max(abs(base_window.mean()), 1e-300)),
        "force_balance_error": float(abs(-base - wall - weight) / weight),
        "step": int(step),
    }


def check_settled(state: dict[str, float]) -> None:
    problems = []
    if not state["kinetic_energy_ratio"] <= KE_TOLERANCE:
        ratio = state["kinetic_energy_ratio"]
        problems.append(f"kinetic energy {ratio:.3g} × m g H (limit {KE_TOLERANCE:g})")
    if not state["base_drift"] <= BASE_DRIFT:
        problems.append(f"base force drifts by {state['base_drift']:.3g} (limit {BASE_DRIFT:g})")
    if not state["force_balance_error"] <= FORCE_BALANCE:
        problems.append(
            f"base + walls carry {state['base_force_n'] + state['wall_force_n']:.4g} N of the weight "
            f"{state['weight_n']:.4g} N (limit ± {FORCE_BALANCE:.0%})"
        )
    if problems:
        raise SettleError(
            "the settled column is not at rest: " + "; ".join(problems) + " — increase cave.dem.settle_s"
        )


def check_filled(filled: int, expected: int, log_path: str | Path) -> None:
    """The deck read the whole fill (``read_data`` stops with an ERROR otherwise: a second check)."""
    if filled != expected:
        raise SettleError(f"the fill holds {filled} elements, {expected} were written (log: {log_path})")


def run_settle(setup: CaveSetup, workdir: str | Path, log_path: str | Path, ranks: int = 1) -> dict:
    """Fill and settle the sector; writes ``settled.restart``; returns the rest state and run numbers."""
    workdir = Path(workdir)
    areas = write_meshes(setup, workdir)
    layers = write_element_files(setup, workdir, SETTLE_STREAM)
    text = render_template(TEMPLATE, "settle", deck_values(setup, SETTLE_FILES))
    deck = write_deck(workdir / "settle.in", text)
    progress = ThermoProgress("cave settle", setup.settle_steps)
    result = run_liggghts(deck, workdir, log_path, ranks=ranks, on_line=progress.line)
    check_filled(int(result.marks["filled_atoms"]), fill_count(setup), log_path)
    state = settle_state(read_ave_time(workdir / SETTLE_FILES["settle_file"]), setup)
    g = setup.geometry
    state.update(
        elements=int(result.marks["settled_atoms"]),
        expected_elements=setup.expected_elements(),
        fill_elements=int(result.marks["filled_atoms"]),
        top_up_layers=int(result.marks["settle_layers"]),
        settle_extensions=int(result.marks["settle_extensions"]),
        trimmed_elements=int(float(result.marks["trimmed_atoms"])),
        top_up_layers_written=layers,
        overburden_pa=state["weight_n"] / g.footprint_m2,
        base_stress_pa=state["base_force_n"] / g.footprint_m2,
        wall_share=state["wall_force_n"] / state["weight_n"],
        gravity_m_s2=STANDARD_GRAVITY_M_S2,
        wall_time_s=result.wall_time_s,
        atom_steps_per_s=result.atom_steps_per_s,
        timestep_s=setup.timestep_s,
        timestep_fraction_of_critical={k: setup.timestep_s / v for k, v in setup.time_limits_s().items()},
        **areas,
    )
    check_settled(state)
    return state


def run_draw(
    setup: CaveSetup, settle_dir: str | Path, workdir: str | Path, log_path: str | Path, ranks: int = 1
) -> dict:
    """Draw the sector settled in ``settle_dir`` by the schedule, in ``workdir``: sampled frames under
    ``frames/``, drawn elements under ``drawn/`` (the restart and meshes are copied in first).

    The deck's loop is bounded (:meth:`CaveSetup.max_events`); a draw that ends there with a drawpoint
    short of the final month raises :class:`HangUpError` (:func:`check_draw_complete`)."""
    settle_dir, workdir = Path(settle_dir), Path(workdir)
    for name in (*MESH_FILES.values(), DRAW_FILES["restart_file"]):
        if settle_dir.resolve() != workdir.resolve():
            (workdir / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(settle_dir / name, workdir / name)
    for folder in ("frames", "drawn", "top_up", "energy"):
        for old in (workdir / folder).glob("*"):
            old.unlink()
    layers = write_element_files(setup, workdir, DRAW_STREAM)
    deck = write_deck(workdir / "draw.in", render_template(TEMPLATE, "draw", deck_values(setup, DRAW_FILES)))
    progress = DrawProgress(setup.draw_months, setup.event_steps)
    meter = meter_for(setup, workdir)

    def on_line(line: str) -> None:
        progress.line(line)
        if ranks == 1 and is_progress_line(line):  # after every event, beside the one rank
            meter.consume_ready()

    result = run_liggghts(
        deck, workdir, log_path, ranks=ranks, output_dirs=("frames", "drawn", "energy"), on_line=on_line
    )
    if meter.frames and meter.start_step != int(result.marks["draw_start_step"]):
        raise RuntimeError(f"the first energy frame (step {meter.start_step}) is not the draw's first step")
    meter.start_step = int(result.marks["draw_start_step"])
    budget = meter.finish()
    write_work_table(workdir / WORK_TABLE, meter.work_table())
    marks = result.marks
    log = read_draw_log(workdir / "drawn", setup.schedule)
    drawn = log.table.groupby("drawpoint")["mass_kg"].sum()
    summary = {
        "draw_start_step": int(marks["draw_start_step"]),
        "draw_end_step": int(marks["draw_end_step"]),
        "events": int(marks["events"]),
        "max_events": setup.max_events(),
        "drawn_kg_liggghts": float(marks["drawn_kg"]),
        "slowest_month": float(marks["slowest_month"]),
        "drawpoint_months": [
            float(plan.month_of(drawn.get(k, 0.0))) for k, plan in enumerate(setup.schedule.plans)
        ],
        "remaining_elements": int(marks["remaining_atoms"]),
        "top_up_layers": int(marks["draw_layers"]),
        "top_up_layers_written": layers,
        "wall_time_s": result.wall_time_s,
        "atom_steps_per_s": result.atom_steps_per_s,
        "energy_budget": budget,
    }
    check_draw_complete(summary, setup)
    return summary


def check_draw_complete(summary: dict, setup: CaveSetup) -> None:
    """:class:`HangUpError` naming the drawpoints whose clock stopped short of the final month."""
    if summary["slowest_month"] >= setup.draw_months:
        return
    short = [
        f"{k} at month {month:.3g}"
        for k, month in enumerate(summary["drawpoint_months"])
        if month < setup.draw_months
    ]
    raise HangUpError(
        f"the draw stopped after {summary['events']} events (it stops when no element is drawn for "
        f"{setup.hang_up_idle_events()} events in a row, or at {summary['max_events']}) with "
        f"drawpoint {', '.join(short)} of {setup.draw_months:g} months: a drawpoint hung up (its "
        "extraction zone stayed empty); widen cave.sector.opening_m or use smaller elements",
        summary,
    )
