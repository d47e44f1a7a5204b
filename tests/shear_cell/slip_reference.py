"""Every-step reference slip work from consecutive dump frames (docs/design.md §6, measured pitfall).

Independent of the estimator in :mod:`cavefrag.shear_cell.slipwork`: no sliding test, no normal force
and no velocity from the dumped state of the force step. Between consecutive steps n → n+1,
LIGGGHTS's ``tangential history`` does (``tangential_model_history.h``)

    h_trial = P(h_n + v_t,rel · dt),   P the projection on the contact plane at x_{n+1},
    h_{n+1} = h_trial                      if K_t |h_trial| ≤ μ |F_n|,
    h_{n+1} = h_trial · μ|F_n| / (K_t |h_trial|)   otherwise (the friction cap),

with the half-step velocities of velocity Verlet. So the slip length the cap removed in the step is
|h_trial − h_{n+1}| (zero for a sticking contact), and the capped force μ|F_n| of the force step is
K_t |h_{n+1}| for a capped contact. The slip work of the step is their product.

Here the half-step translational velocity is the position increment (x_{n+1} − x_n)/dt (exact in
velocity Verlet, periodic minimum image), the half-step spin of a sample particle is
ω_n + ½ dt T_n / (0.4 m r²) from frame n (the start-of-step kick; the mean ½(ω_n + ω_{n+1}) when
the dump has no torque); plate spheres do not spin. The contact history and ids come from the
``dump local`` of ``compute pair/gran/local``, located through its header by the compute's fixed
column order (docs/design.md §5) and the keywords of the deck's ``compute pgl`` line; the atom dump's
columns are read from the deck's dump line (not from the package's tuples).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from cavefrag.liggghts.dumps import DumpFrame, read_binary_dump, read_text_dump

SAMPLE_TYPE, PLATE_TYPE = 1, 2
INERTIA_FACTOR = 0.4  # solid sphere, LIGGGHTS fix nve/sphere
WIDTHS = {"pos": 6, "vel": 6, "id": 3, "force": 3, "force_normal": 3, "force_tangential": 3}
WIDTHS |= {"torque": 3, "torque_normal": 3, "torque_tangential": 3, "history": 3, "contactArea": 1}
WIDTHS |= {"delta": 1}  # compute_pair_gran_local.cpp: this order whatever order the keywords come in


def _pgl_names(keywords: list[str]) -> tuple[str, str, tuple[str, str, str]]:
    """``c_pgl[k]`` names of id1, id2 and the three history values for a keyword list."""
    start, first = 1, {}
    for name, width in WIDTHS.items():
        if name in keywords:
            first[name] = start
            start += width
    ids, history = first["id"], first["history"]
    return f"c_pgl[{ids}]", f"c_pgl[{ids + 1}]", tuple(f"c_pgl[{history + k}]" for k in range(3))


@dataclass(frozen=True)
class ReferenceSlip:
    """Per-step reference slip work: ``steps[k]`` is the step n+1 that ends step interval k."""

    steps: NDArray[np.int64]
    total_j: NDArray[np.float64]  # (K,) slip work of all contacts but plate–plate ones
    per_atom_j: NDArray[np.float64]  # (K, N) half of each contact's work to each of its particles
    ids: NDArray[np.int64]  # atom ids of the per-atom columns
    types: NDArray[np.int64]


def _contact_table(frame: DumpFrame, names) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Canonical pair ids (smaller id first) and the history of particle 1 relative to 2."""
    columns = list(frame.columns)
    if frame.n_rows == 0:
        return np.zeros((0, 2), dtype=np.int64), np.zeros((0, 3))
    id1 = frame.data[:, columns.index(names[0])].astype(np.int64)
    id2 = frame.data[:, columns.index(names[1])].astype(np.int64)
    history = frame.data[:, [columns.index(c) for c in names[2]]].copy()
    swap = id1 > id2
    history[swap] *= -1.0  # the history of j relative to i is the negative
    pairs = np.column_stack([np.where(swap, id2, id1), np.where(swap, id1, id2)])
    return pairs, history


def _minimum_image(vectors: NDArray[np.float64], box: NDArray[np.float64]) -> NDArray[np.float64]:
    out = vectors.copy()
    length = box[:, 1] - box[:, 0]
    for axis in (0, 1):  # periodic x and y
        out[:, axis] -= length[axis] * np.round(out[:, axis] / length[axis])
    return out


def reference_from_run(workdir: Path, timestep_s: float, kt_of: Callable) -> ReferenceSlip:
    """:func:`reference_slip` of a shear run in ``workdir`` (deck ``shear.in``, dumps in ``post/``)."""
    deck = (workdir / "shear.in").read_text()
    atom_line = re.search(r"^dump\s+\S+\s+all\s+custom\s+\S+\s+(\S+)\s+(.*?)\s*$", deck, re.M)
    contact_line = re.search(r"^dump\s+\S+\s+all\s+local\s+\S+\s+(\S+)", deck, re.M)
    keywords = re.search(r"^compute\s+pgl\s+all\s+pair/gran/local\s+(.*?)\s*$", deck, re.M)
    assert atom_line and contact_line and keywords, "shear deck without the expected dump lines"
    atoms = read_binary_dump(workdir / atom_line.group(1), tuple(atom_line.group(2).split()))
    contacts = read_text_dump(workdir / contact_line.group(1))
    names = _pgl_names(keywords.group(1).split())
    return reference_slip(atoms, contacts, timestep_s, kt_of, names)


def reference_slip(
    atoms: list[DumpFrame],
    contacts: list[DumpFrame],
    timestep_s: float,
    kt_of: Callable,
    names: tuple[str, str, tuple[str, str, str]],
) -> ReferenceSlip:
    """Reference slip work of every step from frames dumped every step.

    ``kt_of(radius_i, radius_j, overlap)`` gives K_t (N/m) of each contact; ``names`` are the column
    names of id1, id2 and the history in the contact frames.
    """
    atoms_by_step = {f.step: f for f in atoms}
    contacts_by_step = {f.step: f for f in contacts}
    steps = sorted(s for s in atoms_by_step if {s, s - 1} <= atoms_by_step.keys() & contacts_by_step.keys())
    first = atoms_by_step[steps[0]]
    ids = first.column("id").astype(np.int64)
    types = first.column("type").astype(np.int64)
    lookup = np.full(int(ids.max()) + 1, -1, dtype=np.int64)
    lookup[ids] = np.arange(ids.size)
    totals, per_atom = [], []
    dt = timestep_s
    for step in steps:
        a0, a1 = atoms_by_step[step - 1], atoms_by_step[step]
        if not (np.array_equal(a0.column("id"), ids) and np.array_equal(a1.column("id"), ids)):
            raise ValueError(f"step {step}: atom dumps must hold the same atoms sorted by id")
        x0, x1 = a0.columns_of("x", "y", "z"), a1.columns_of("x", "y", "z")
        v_half = _minimum_image(x1 - x0, a1.box_m) / dt
        omega0 = a0.columns_of("omegax", "omegay", "omegaz")
        if "tqx" in a0.columns:
            inertia = INERTIA_FACTOR * a0.column("mass") * a0.column("radius") ** 2
            omega_half = omega0 + 0.5 * dt * a0.columns_of("tqx", "tqy", "tqz") / inertia[:, None]
        else:
            omega_half = 0.5 * (omega0 + a1.columns_of("omegax", "omegay", "omegaz"))
        omega_half[types != SAMPLE_TYPE] = omega0[types != SAMPLE_TYPE]
        pairs1, h1 = _contact_table(contacts_by_step[step], names)
        pairs0, h0_rows = _contact_table(contacts_by_step[step - 1], names)
        previous = {(int(p), int(q)): k for k, (p, q) in enumerate(pairs0)}
        h0 = np.zeros_like(h1)
        for k, (p, q) in enumerate(pairs1):
            row = previous.get((int(p), int(q)))
            if row is not None:
                h0[k] = h0_rows[row]
        i, j = lookup[pairs1[:, 0]], lookup[pairs1[:, 1]]
        keep = ~((types[i] == PLATE_TYPE) & (types[j] == PLATE_TYPE))
        i, j, h0, h1 = i[keep], j[keep], h0[keep], h1[keep]
        radius = a1.column("radius")
        branch = _minimum_image(x1[i] - x1[j], a1.box_m)
        distance = np.linalg.norm(branch, axis=1)
        normal = branch / distance[:, None]
        overlap = radius[i] + radius[j] - distance
        arm_i, arm_j = radius[i] - 0.5 * overlap, radius[j] - 0.5 * overlap
        v_rel = v_half[i] - v_half[j]
        v_rel -= np.sum(v_rel * normal, axis=1)[:, None] * normal
        v_rel -= np.cross(arm_i[:, None] * omega_half[i] + arm_j[:, None] * omega_half[j], normal)
        trial = h0 + v_rel * dt
        trial -= np.sum(trial * normal, axis=1)[:, None] * normal
        slip_m = np.linalg.norm(trial - h1, axis=1)
        capped_force = kt_of(radius[i], radius[j], overlap) * np.linalg.norm(h1, axis=1)
        work = capped_force * slip_m
        atom_work = np.zeros(ids.size)
        np.add.at(atom_work, i, 0.5 * work)
        np.add.at(atom_work, j, 0.5 * work)
        totals.append(work.sum())
        per_atom.append(atom_work)
    return ReferenceSlip(
        steps=np.asarray(steps, dtype=np.int64),
        total_j=np.asarray(totals),
        per_atom_j=np.asarray(per_atom),
        ids=ids,
        types=types,
    )
