"""Shear-stage histories: per-particle slip work per sample, stresses, energies and the energy balance.

Samples are the dumped steps after the step the shear stage started from (the restart's); each
interval runs from the previous sample (the start step for the first) to the sample, and its work is
the rate at the sample times the interval's length. Each particle of a contact receives half of
P_c Δt; plate particles are not in the ensemble (docs/design.md §6).
"""

from __future__ import annotations

import itertools
from collections.abc import Container, Iterable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from cavefrag.liggghts.dumps import DumpFrame
from cavefrag.shear_cell.setup import SAMPLE_TYPE, ShearCellSetup
from cavefrag.shear_cell.slipwork import slip_sample

HISTORY_UNITS = {
    "step": "1",
    "time_s": "s",
    "strain": "1",
    "sigma_n_pa": "Pa",
    "tau_pa": "Pa",
    "gap_m": "m",
    "particle_id": "1",
    "radius_m": "m",
    "mass_kg": "kg",
    "slip_work_j": "J",
    "slip_total_j": "J",
    "damping_j": "J",
    "elastic_j": "J",
    "kinetic_j": "J",
    "plate_work_j": "J",
    "plate_normal_work_j": "J",
}
"""Unit of every :class:`ShearHistory` array, stored with it in HDF5."""


@dataclass(frozen=True)
class ShearHistory:
    """Shear-stage histories at the samples k = 1..S (increments over the interval ending at sample k)."""

    step: NDArray[np.int64]
    time_s: NDArray[np.float64]
    strain: NDArray[np.float64]  # Γ at the end of each interval (plate travel / gap)
    sigma_n_pa: NDArray[np.float64]
    tau_pa: NDArray[np.float64]
    gap_m: NDArray[np.float64]
    particle_id: NDArray[np.int64]  # sample particles only (plates excluded)
    radius_m: NDArray[np.float64]
    mass_kg: NDArray[np.float64]
    slip_work_j: NDArray[np.float64]  # (S, P) per-particle slip work of each interval
    slip_total_j: NDArray[np.float64]  # (S,) Σ_c P_c Δt over all contacts, plate contacts included
    damping_j: NDArray[np.float64]  # (S,) estimated viscous dissipation of each interval
    elastic_j: NDArray[np.float64]  # (S,) stored contact energy at the sample
    kinetic_j: NDArray[np.float64]  # (S,) translational + rotational KE of the sample at the sample
    plate_work_j: NDArray[np.float64]  # (S,) shear work τ·A·travel of each interval
    plate_normal_work_j: NDArray[np.float64]  # (S,) work of the servo load (−F_z v_z) of each interval
    gravity_work_j: float  # work of gravity on the sample over the shear stage

    def energy_balance(self) -> dict[str, float]:
        """Shear-stage energy budget (J) between the first and the last sample: plate work (shear and
        servo) and gravity against slip, damping and the change of stored (elastic + kinetic) energy.

        The intervals summed are those ending at samples 2..S, the span over which the stored energy
        and the gravity work are taken."""
        plate = float(self.plate_work_j[1:].sum())
        slip = float(self.slip_total_j[1:].sum())
        damping = float(self.damping_j[1:].sum())
        stored = float(self.elastic_j[-1] - self.elastic_j[0] + self.kinetic_j[-1] - self.kinetic_j[0])
        normal = float(self.plate_normal_work_j[1:].sum())
        return {
            "plate_shear_work_j": plate,
            "plate_normal_work_j": normal,
            "gravity_work_j": self.gravity_work_j,
            "slip_work_j": slip,
            "damping_j": damping,
            "stored_energy_change_j": stored,
            "slip_fraction_of_plate_work": slip / plate if plate > 0 else float("nan"),
            "unaccounted_j": plate + normal + self.gravity_work_j - slip - damping - stored,
        }


def _sorted_by_id(frame: DumpFrame) -> DumpFrame:
    order = np.argsort(frame.column("id"), kind="stable")
    return DumpFrame(frame.step, frame.box_m, frame.columns, frame.data[order])


def _in_step_order(frames: Iterable[DumpFrame], what: str, start_step: int) -> Iterator[DumpFrame]:
    """The frames of ``frames`` after ``start_step``; every frame must come after the one before it."""
    previous: int | None = None
    for frame in frames:
        if previous is not None and frame.step <= previous:
            raise ValueError(
                f"{what} dump: step {frame.step} after step {previous} (frames must come in increasing "
                "step order)"
            )
        previous = frame.step
        if frame.step > start_step:
            yield frame


def _common_frames(
    atom_frames: Iterable[DumpFrame],
    contact_frames: Iterable[DumpFrame],
    stress_steps: Container[int],
    start_step: int,
) -> Iterator[tuple[DumpFrame, DumpFrame]]:
    """(atoms sorted by id, contacts) of each step after ``start_step`` found in both dumps and in
    ``stress_steps``, in step order: a merge of the two streams, holding one frame of each. Both are
    consumed to their end, so a reader's checks (truncation, columns) run on every frame."""
    atoms = _in_step_order(atom_frames, "atom", start_step)
    contacts = _in_step_order(contact_frames, "contact", start_step)
    a, c = next(atoms, None), next(contacts, None)
    while a is not None and c is not None:
        if a.step < c.step:
            a = next(atoms, None)
        elif c.step < a.step:
            c = next(contacts, None)
        else:
            if a.step in stress_steps:
                yield _sorted_by_id(a), c
            a, c = next(atoms, None), next(contacts, None)
    for _ in atoms:
        pass
    for _ in contacts:
        pass


def _first_rows(values: NDArray[np.float64], n_rows: int) -> NDArray[np.float64]:
    """``values`` itself if it has ``n_rows`` rows, else a view of its first ``n_rows`` (no copy)."""
    return values if values.shape[0] == n_rows else values[:n_rows]


def shear_history(
    atom_frames: Iterable[DumpFrame],
    contact_frames: Iterable[DumpFrame],
    stress_rows: NDArray[np.float64],
    energy_rows: NDArray[np.float64],
    setup: ShearCellSetup,
    start_step: int,
) -> ShearHistory:
    """Combine the shear run's dumps and logs into per-sample histories (see :class:`ShearHistory`).

    ``atom_frames`` and ``contact_frames`` are consumed once, in step order (each in increasing step
    order, as LIGGGHTS writes them; lazy iterators such as :func:`cavefrag.liggghts.dumps.iter_binary_dump`
    keep one frame of each in memory; docs/design.md §12). The samples are the steps after ``start_step``
    (the step the shear stage started from, the restart's) that are in both dumps and in
    ``stress_rows``, the ``fix ave/time`` rows (step, σ_N, τ, gap, v_z) averaged over each sample
    interval; ``energy_rows`` (step, KE, rotational KE) at the samples (NaN kinetic energy for a
    sample without one). Only the history's arrays grow with the run: ``slip_work_j`` is allocated
    for one sample per stress row after ``start_step`` (pages of samples that never come are not
    touched) and cut to the samples found.
    """
    stress_by_step = {int(r[0]): r for r in stress_rows}
    energy_by_step = {int(r[0]): r for r in energy_rows}
    pairs = _common_frames(atom_frames, contact_frames, stress_by_step, start_step)
    head = list(itertools.islice(pairs, 3))
    if len(head) < 3:
        raise ValueError(f"need at least 3 common samples of atoms, contacts and stresses, got {len(head)}")
    first = head[0][0]
    sample_rows = first.column("type").astype(int) == SAMPLE_TYPE
    particle_id = first.column("id").astype(np.int64)[sample_rows]
    n_max, n_p = sum(step > start_step for step in stress_by_step), particle_id.size
    slip_work = np.zeros((n_max, n_p))
    slip_total, damping, elastic, kinetic = (np.zeros(n_max) for _ in range(4))
    steps: list[int] = []
    previous, last = start_step, first
    samples = itertools.chain(head, pairs)
    del head  # the chain releases the first pairs once past them
    for k, (atoms, contacts) in enumerate(samples):
        step = atoms.step
        if not np.array_equal(atoms.column("id").astype(np.int64)[sample_rows], particle_id):
            raise ValueError(f"atom dump at step {step}: particles changed (dump_modify sort id expected)")
        interval = (step - previous) * setup.timestep_s
        sample = slip_sample(atoms, contacts, setup)
        per_atom = np.zeros(atoms.n_rows)
        half = 0.5 * sample.power_w * interval
        np.add.at(per_atom, sample.i, half)
        np.add.at(per_atom, sample.j, half)
        slip_work[k] = per_atom[sample_rows]
        slip_total[k] = sample.power_w.sum() * interval
        damping[k] = sample.damping_power_w.sum() * interval
        elastic[k] = sample.elastic_energy_j.sum()
        kinetic[k] = energy_by_step[step][1:3].sum() if step in energy_by_step else np.nan
        steps.append(step)
        previous, last = step, atoms
    n_s = len(steps)
    step_arr = np.asarray(steps, dtype=np.int64)
    interval_s = np.diff(np.concatenate([[start_step], step_arr])) * setup.timestep_s
    area = setup.length_x_m * setup.length_y_m
    stress = np.array([stress_by_step[s] for s in steps])
    travel = setup.plate_speed_m_s * setup.timestep_s * (step_arr - start_step)
    strain_increment = np.diff(np.concatenate([[0.0], travel])) / stress[:, 3]
    z_first = first.column("z")[sample_rows]
    z_last = last.column("z")[sample_rows]
    masses = first.column("mass")[sample_rows]
    return ShearHistory(
        step=step_arr,
        time_s=(step_arr - start_step) * setup.timestep_s,
        strain=np.cumsum(strain_increment),
        sigma_n_pa=stress[:, 1],
        tau_pa=stress[:, 2],
        gap_m=stress[:, 3],
        particle_id=particle_id,
        radius_m=first.column("radius")[sample_rows],
        mass_kg=masses,
        slip_work_j=_first_rows(slip_work, n_s),
        slip_total_j=_first_rows(slip_total, n_s),
        damping_j=_first_rows(damping, n_s),
        elastic_j=_first_rows(elastic, n_s),
        kinetic_j=_first_rows(kinetic, n_s),
        plate_work_j=-stress[:, 2] * area * setup.plate_speed_m_s * interval_s,
        plate_normal_work_j=-stress[:, 1] * area * stress[:, 4] * interval_s,
        gravity_work_j=float(np.sum(masses * STANDARD_GRAVITY_M_S2 * (z_first - z_last))),
    )


def history_datasets(history: ShearHistory) -> dict[str, tuple[np.ndarray, str]]:
    """The HDF5 datasets of a history, each with its unit."""
    return {name: (getattr(history, name), unit) for name, unit in HISTORY_UNITS.items()}


def load_history(arrays: Mapping[str, np.ndarray], gravity_work_j: float = 0.0) -> ShearHistory:
    """Rebuild a :class:`ShearHistory` from the arrays read back from HDF5."""
    return ShearHistory(**{name: arrays[name] for name in HISTORY_UNITS}, gravity_work_j=gravity_work_j)
