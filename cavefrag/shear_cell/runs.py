"""Shear-cell runs in LIGGGHTS: compaction to σ_N, the shear stage, and reading its outputs."""

from __future__ import annotations

from pathlib import Path

from cavefrag.liggghts.ave_time import read_ave_time
from cavefrag.shear_cell.history import ShearHistory, shear_history
from cavefrag.shear_cell.setup import (
    ATOM_COLUMNS,
    COMPACT_FILES,
    SHEAR_FILES,
    TEMPLATE,
    ShearCellSetup,
    deck_values,
)

SERVO_TOLERANCE = 0.05
"""The servo must hold the mean σ_N of the shear stage within 5 % of the target."""


def run_compaction(
    setup: ShearCellSetup, sigma_n_pa: float, workdir: str | Path, log_path: str | Path, ranks: int = 1
) -> dict:
    """Build, fill, settle and load one sample to σ_N; writes ``compacted.restart`` in ``workdir``.

    Returns the run summary: particles inserted, gap and mean σ_N over the last ramp-free 20 % of
    the hold, wall time and atom-steps per second.
    """
    from cavefrag.liggghts.decks import render_template, write_deck
    from cavefrag.liggghts.runner import check_inserted, run_liggghts

    workdir = Path(workdir)
    deck = write_deck(
        workdir / "compact.in",
        render_template(TEMPLATE, "compact", deck_values(setup, sigma_n_pa, COMPACT_FILES)),
    )
    result = run_liggghts(deck, workdir, log_path, ranks=ranks)
    inserted = check_inserted(result, setup.particles)
    stress = read_ave_time(workdir / COMPACT_FILES["stress_file"])
    tail = stress[-max(1, len(stress) // 5) :]
    return {
        "sigma_n_target_pa": float(sigma_n_pa),
        "sigma_n_end_pa": float(tail[:, 1].mean()),
        "gap_m": float(tail[:, 3].mean()),
        "inserted": inserted,
        "restart_step": int(stress[-1, 0]) + 1,
        "wall_time_s": result.wall_time_s,
        "atom_steps_per_s": result.atom_steps_per_s,
        "timestep_s": setup.timestep_s,
    }


def run_shear(
    setup: ShearCellSetup,
    sigma_n_pa: float,
    gap_m: float,
    workdir: str | Path,
    log_path: str | Path,
    ranks: int = 1,
):
    """Resume ``compacted.restart`` in ``workdir`` and shear to ``strain_target``; dumps go to ``post/``."""
    from cavefrag.liggghts.decks import render_template, write_deck
    from cavefrag.liggghts.runner import run_liggghts

    workdir = Path(workdir)
    values = deck_values(setup, sigma_n_pa, SHEAR_FILES, setup.shear_steps(gap_m))
    deck = write_deck(workdir / "shear.in", render_template(TEMPLATE, "shear", values))
    return run_liggghts(deck, workdir, log_path, ranks=ranks, output_dirs=["post"])


def read_shear_run(setup: ShearCellSetup, workdir: str | Path, start_step: int) -> ShearHistory:
    """Read the shear run's dumps and logs in ``workdir`` into a :class:`ShearHistory`."""
    from cavefrag.liggghts.dumps import read_binary_dump, read_text_dump

    workdir = Path(workdir)
    atoms = read_binary_dump(workdir / SHEAR_FILES["atoms_dump"], ATOM_COLUMNS)
    contacts = read_text_dump(workdir / SHEAR_FILES["contacts_dump"])
    return shear_history(
        atoms,
        contacts,
        read_ave_time(workdir / SHEAR_FILES["stress_file"]),
        read_ave_time(workdir / SHEAR_FILES["energy_file"]),
        setup,
        start_step,
    )


def servo_error(history: ShearHistory, sigma_n_pa: float) -> float:
    """Relative error of the mean σ_N held by the servo during shear."""
    return float(abs(history.sigma_n_pa.mean() - sigma_n_pa) / sigma_n_pa)
