"""Shear-cell runs in LIGGGHTS: compaction to σ_N, the shear stage, and reading its outputs
(docs/design.md §6).

Compaction holds the load until the sample is steady: after the deck's hold, and after each further
hold of ``hold_steps`` (at most ``hold_extensions``), the mean σ_N over the last quarter of the hold
must be within ``compaction_tolerance`` of the target and the gap must not drift by more than that
fraction between the window's halves; otherwise the compaction fails with the numbers. The step the
shear stage starts from is the one the restart holds, printed by the deck when it writes it.

Binary dumps have no header: the rendered deck's dump lines are checked against the column tuples of
:mod:`cavefrag.shear_cell.setup` before the shear run and again before its dumps are read.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from cavefrag.core.progress import ThermoProgress
from cavefrag.liggghts.ave_time import read_ave_time
from cavefrag.liggghts.decks import render_template, write_deck
from cavefrag.liggghts.dumps import DumpFrame, iter_binary_dump, iter_text_dump
from cavefrag.liggghts.runner import LiggghtsError, check_inserted, run_liggghts
from cavefrag.shear_cell.history import ShearHistory, shear_history
from cavefrag.shear_cell.setup import (
    ATOM_COLUMNS,
    COMPACT_FILES,
    CONTACT_COLUMNS,
    CONTACT_DUMP_COLUMNS,
    PGL_KEYWORDS,
    SHEAR_FILES,
    TEMPLATE,
    ShearCellSetup,
    deck_values,
    hold_files,
)

SERVO_TOLERANCE = 0.05
"""The servo must hold the mean σ_N of the shear stage within 5 % of the target."""
SHEAR_DECK = "shear.in"


class CompactionError(ValueError):
    """The compacted sample did not reach a steady σ_N and gap within the allowed holds."""


def compaction_state(stress_rows: NDArray[np.float64], sigma_n_pa: float, window_steps: int) -> dict:
    """Mean σ_N and gap over the last ``window_steps`` of ``fix ave/time`` rows (step, σ_N, τ, gap, v_z),
    the relative σ_N error and the relative gap drift between the window's two halves."""
    end = stress_rows[-1, 0]
    window = stress_rows[stress_rows[:, 0] > end - window_steps]
    if len(window) < 2:
        window = stress_rows[-2:]
    half = len(window) // 2
    gap = float(window[:, 3].mean())
    sigma = float(window[:, 1].mean())
    return {
        "sigma_n_pa": sigma,
        "gap_m": gap,
        "sigma_error": abs(sigma - sigma_n_pa) / sigma_n_pa,
        "gap_drift": abs(float(window[half:, 3].mean() - window[:half, 3].mean())) / gap,
        "window_steps": int(end - window[0, 0]) + int(window[1, 0] - window[0, 0]),
    }


def is_steady(state: dict, tolerance: float) -> bool:
    """σ_N on target and the gap at rest, both within ``tolerance`` (relative)."""
    return state["sigma_error"] <= tolerance and state["gap_drift"] <= tolerance


def run_compaction(
    setup: ShearCellSetup, sigma_n_pa: float, workdir: str | Path, log_path: str | Path, ranks: int = 1
) -> dict:
    """Build, fill, settle and load one sample to σ_N, holding until steady; writes ``compacted.restart``.

    Returns the run summary: particles inserted, mean σ_N and gap over the steadiness window, the
    step the restart holds, holds used, wall time and atom-steps per second. Raises
    :class:`CompactionError` with σ_N and the gap when the sample is not steady after the holds.
    """

    workdir, log_path = Path(workdir), Path(log_path)
    deck = write_deck(
        workdir / "compact.in",
        render_template(TEMPLATE, "compact", deck_values(setup, sigma_n_pa, COMPACT_FILES)),
    )
    result = run_liggghts(deck, workdir, log_path, ranks=ranks)
    inserted = check_inserted(result, setup.particles)
    window = max(setup.hold_steps // 4, 2 * setup.sample_every_steps)
    state = compaction_state(read_ave_time(workdir / COMPACT_FILES["stress_file"]), sigma_n_pa, window)
    wall, atom_steps_per_s, results = result.wall_time_s, [result.atom_steps_per_s], [result]
    extension = 0
    while not is_steady(state, setup.compaction_tolerance) and extension < setup.hold_extensions:
        extension += 1
        files = hold_files(extension)
        deck = write_deck(
            workdir / f"compact_hold{extension}.in",
            render_template(TEMPLATE, "hold", deck_values(setup, sigma_n_pa, files)),
        )
        hold_log = log_path.with_name(f"{log_path.stem}_hold{extension}{log_path.suffix}")
        result = run_liggghts(deck, workdir, hold_log, ranks=ranks)
        results.append(result)
        wall += result.wall_time_s
        atom_steps_per_s.append(result.atom_steps_per_s)
        state = compaction_state(read_ave_time(workdir / files["stress_file"]), sigma_n_pa, window)
    restart_step = _restart_step(result)
    if not is_steady(state, setup.compaction_tolerance):
        raise CompactionError(
            f"compaction not steady after {restart_step} steps ({extension} extra holds of "
            f"{setup.hold_steps}): over the last {state['window_steps']} steps sigma_N "
            f"{state['sigma_n_pa']:.1f} Pa vs target {sigma_n_pa:.1f} Pa ({state['sigma_error']:.2%} off), "
            f"gap {state['gap_m']:.5g} m drifting {state['gap_drift']:.2%} (tolerance "
            f"{setup.compaction_tolerance:.2%}; log: {result.log_path})"
        )
    return {
        "sigma_n_target_pa": float(sigma_n_pa),
        "sigma_n_end_pa": state["sigma_n_pa"],
        "gap_m": state["gap_m"],
        "sigma_error": state["sigma_error"],
        "gap_drift": state["gap_drift"],
        "inserted": inserted,
        "restart_step": restart_step,
        "hold_extensions_used": extension,
        "wall_time_s": wall,
        "atom_steps_per_s": float(np.mean(atom_steps_per_s)),
        "timestep_s": setup.timestep_s,
    }


def _restart_step(result) -> int:
    if "restart_step" not in result.marks:
        raise LiggghtsError(f"no 'CAVEFRAG restart_step' line in {result.log_path}")
    return int(float(result.marks["restart_step"]))


def _dump_line_columns(deck: str, command: str) -> list[tuple[str, ...]]:
    return [tuple(m.group(1).split()) for m in re.finditer(rf"^{command}\s+(.*?)\s*$", deck, re.M)]


def check_dump_columns(deck: str) -> None:
    """Check a rendered shear deck's dump lines and ``compute pgl`` keywords against the tuples the
    readers label the columns with (``ValueError`` naming what differs)."""
    expected = {
        "atom dump columns": (r"dump\s+sample_atoms\s+all\s+custom\s+\S+\s+\S+", ATOM_COLUMNS),
        "contact dump columns": (r"dump\s+sample_contacts\s+all\s+local\s+\S+\s+\S+", CONTACT_DUMP_COLUMNS),
        "compute pair/gran/local keywords": (r"compute\s+pgl\s+all\s+pair/gran/local", PGL_KEYWORDS),
    }
    for what, (command, columns) in expected.items():
        found = _dump_line_columns(deck, command)
        if not found:
            raise ValueError(f"deck has no line for the {what} ({command!r})")
        for listed in found:
            if listed != columns:
                raise ValueError(f"deck {what} {listed} differ from {columns} that the reader assumes")


def run_shear(
    setup: ShearCellSetup,
    sigma_n_pa: float,
    gap_m: float,
    workdir: str | Path,
    log_path: str | Path,
    ranks: int = 1,
):
    """Resume ``compacted.restart`` in ``workdir`` and shear to ``strain_target``; dumps go to ``post/``."""

    workdir = Path(workdir)
    values = deck_values(setup, sigma_n_pa, SHEAR_FILES, setup.shear_steps(gap_m))
    text = render_template(TEMPLATE, "shear", values)
    check_dump_columns(text)
    deck = write_deck(workdir / SHEAR_DECK, text)
    progress = ThermoProgress(f"shear run at {sigma_n_pa:.4g} Pa", setup.shear_steps(gap_m))
    return run_liggghts(deck, workdir, log_path, ranks=ranks, output_dirs=["post"], on_line=progress.line)


def _labelled_contacts(frames: Iterable[DumpFrame]) -> Iterator[DumpFrame]:
    """Contact frames with their ``c_pgl[k]`` header checked and the columns named by meaning (lazily:
    each frame is checked when the iterator reaches it)."""
    for frame in frames:
        if frame.columns != CONTACT_DUMP_COLUMNS:
            raise ValueError(
                f"contact dump at step {frame.step}: columns {frame.columns} "
                f"differ from {CONTACT_DUMP_COLUMNS}"
            )
        yield DumpFrame(frame.step, frame.box_m, CONTACT_COLUMNS, frame.data, frame.tilt)


def read_shear_frames(workdir: str | Path) -> tuple[Iterator[DumpFrame], Iterator[DumpFrame]]:
    """The atom and contact frames of the shear run in ``workdir``, columns checked and named.

    The deck that wrote the dumps (``shear.in``) must list the columns the readers assume (checked
    now). The frames come lazily, in file order, each read when its iterator reaches it (one frame of
    each dump in memory; docs/design.md §12): ``list()`` them to keep them all."""

    workdir = Path(workdir)
    check_dump_columns((workdir / SHEAR_DECK).read_text())
    atoms = iter_binary_dump(workdir / SHEAR_FILES["atoms_dump"], ATOM_COLUMNS)
    return atoms, _labelled_contacts(iter_text_dump(workdir / SHEAR_FILES["contacts_dump"]))


def read_shear_run(setup: ShearCellSetup, workdir: str | Path, start_step: int) -> ShearHistory:
    """Read the shear run's dumps and logs in ``workdir`` into a :class:`ShearHistory`.

    ``start_step`` is the step the restart holds (``run_compaction``'s ``restart_step``). The dumps
    are streamed, one atom and one contact frame at a time (:data:`READ_BYTES_PER_PARTICLE_SAMPLE`)."""
    workdir = Path(workdir)
    atoms, contacts = read_shear_frames(workdir)  # checks the deck; reads nothing yet
    stress_rows = read_ave_time(workdir / SHEAR_FILES["stress_file"])
    energy_rows = read_ave_time(workdir / SHEAR_FILES["energy_file"])
    return shear_history(atoms, contacts, stress_rows, energy_rows, setup, start_step)


ENERGY_BALANCE_TOLERANCE = 0.05
"""Largest |unaccounted energy| / plate shear work of a shear run. A sound run leaves 0.04 % (default
cell, dt = 0.1 of the Rayleigh time); at dt = 0.2 of it the integration gains energy: slip work 96×
the plate work, unaccounted −50.8 J against 0.15 J, ω̂ 64× too large (speed_accuracy study)."""

STRAIN_TOLERANCE = 0.05
"""Largest shortfall of the history's final strain below ``strain_target`` (relative): a run cut
short (e.g. a SIGTERM, which LIGGGHTS answers by a forced restart and a normal exit) is refused."""


def check_shear_run(history: ShearHistory, setup: ShearCellSetup) -> dict[str, float]:
    """The shear run's energy budget (:meth:`ShearHistory.energy_balance`), after refusing a run whose
    energy does not balance (an unstable timestep) or that stopped short of its strain target."""
    balance = history.energy_balance()
    plate = balance["plate_shear_work_j"]
    unaccounted = balance["unaccounted_j"]
    if not abs(unaccounted) <= ENERGY_BALANCE_TOLERANCE * abs(plate):
        raise ValueError(
            f"the shear run's energy does not balance: {unaccounted:.3g} J unaccounted against "
            f"{plate:.3g} J of plate work (slip {balance['slip_work_j']:.3g} J, damping "
            f"{balance['damping_j']:.3g} J): the integration is unstable; lower numerics.timestep_fraction "
            f"(dt = {setup.timestep_s:.3g} s)"
        )
    reached = float(history.strain[-1])
    if reached < (1.0 - STRAIN_TOLERANCE) * setup.strain_target:
        raise ValueError(
            f"the shear run reached a strain of {reached:.3g} of its target {setup.strain_target:g}: "
            "it was cut short (interrupted, or its dumps are incomplete)"
        )
    return balance


READ_BYTES_PER_PARTICLE_SAMPLE = 8
"""Memory of :func:`read_shear_run` per particle and sample (B): the history's ``slip_work_j``
(samples × particles float64), its output and the only part that grows with P × S. The dumps are
streamed (docs/design.md §12), one atom and one contact frame at a time. Measured peak above the
interpreter's resident memory after the imports (76 MB; benchmarks/bench_shear_reader_memory.py, CI
cell): 300 particles × 500 / 2000 samples 11.4 / 16.5 MB, 1200 × 1000 / 4000 20.9 / 52.2 MB (38.4 MB
of it the history), 3000 × 500 29.4 MB; fitted 8 B per particle-sample + 9.1 MB + 2.5 kB per particle
+ 0.5 kB per sample. The list reader it replaced held every frame: 800–900 B per particle-sample
(4.4 GB for 1200 × 4000, 4.5 GB for 1500 × 3760, up to 9.5 GB for the study's fine references)."""
READ_BYTES_PER_PARTICLE = 4000
"""Per-frame working set of :func:`read_shear_run` per particle (B): an atom frame and its sorted copy,
a contact frame's text and array, the slip estimator's per-contact temporaries (fitted 0.8–2.6 kB
over several benchmark runs; rounded up as a margin)."""
READ_BYTES_PER_SAMPLE = 2000
"""Memory of :func:`read_shear_run` per sample that does not scale with the particles (B): the stress
and energy logs and the per-sample arrays (fitted 0.5–1.9 kB)."""
READ_FIXED_MB = 16.0
"""Fixed part of :func:`read_shear_run`'s memory above the imports (MB): the text reader's 1 MiB read
window and the parsers' buffers (fitted 8–9.2 MB)."""

COMPACTED_GAP_OVER_FILL = 0.37
"""Compacted gap / loose fill height (:meth:`ShearCellSetup.fill_height_m`), measured on the default
cell at 24.8 kPa (9.35 mm / 25.3 mm): for estimates before the compaction has run."""


def expected_read_memory_mb(setup: ShearCellSetup) -> float:
    """Estimated peak memory (MB) of reading the shear run's dumps, before anything runs: above the
    interpreter with its imports (~80 MB, left to the caller's base), the history arrays
    (:data:`READ_BYTES_PER_PARTICLE_SAMPLE`) plus one frame's working set and the per-sample logs.
    The largest run of the speed_accuracy study as run (3000 particles × 3761 samples, or 1500 ×
    7522) comes to ~127 MB; the measured fit gives 109 MB, 185 MB for the whole process."""
    samples = setup.shear_steps(COMPACTED_GAP_OVER_FILL * setup.fill_height_m()) / setup.sample_every_steps
    per_frame = READ_BYTES_PER_PARTICLE * setup.particles + READ_BYTES_PER_SAMPLE * samples
    history = READ_BYTES_PER_PARTICLE_SAMPLE * setup.particles * samples
    return READ_FIXED_MB + (per_frame + history) / 1.0e6


def servo_error(history: ShearHistory, sigma_n_pa: float) -> float:
    """Relative error of the mean σ_N held by the servo during shear."""
    return float(abs(history.sigma_n_pa.mean() - sigma_n_pa) / sigma_n_pa)
