"""One energy frame of the cave draw: the dissipation rates of every contact summed per element and
the frame's kinetic, potential and elastic energy (:func:`energy_frame`), and the energy a top-up layer
brings in (:func:`top_up_energy`, from the layer files of :func:`read_layers`). The meter that
integrates the frames in time and keeps the budget is :class:`cavefrag.cave.energy.EnergyMeter`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from cavefrag.cave.overlaps import OverlapMaximum, pair_overlap_ratio, wall_overlap_ratio
from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from cavefrag.liggghts.dissipation import LinearContact, half_step_velocities, pair_rates, wall_rates
from cavefrag.liggghts.dump_frame import DumpFrame

CHANNELS = ("slip", "damping", "rolling")
"""The dissipation channels measured per contact (:mod:`cavefrag.liggghts.dissipation`)."""


def read_layers(paths: Sequence[Path]) -> pd.DataFrame:
    """id, mass_kg, radius_m, x_m, y_m, z_m of every element in the top-up data files (``read_data``
    lines ``ID type diameter density x y z`` after ``Atoms``)."""
    rows = []
    for path in paths:
        lines = Path(path).read_text().splitlines()
        start = next(k for k, line in enumerate(lines) if line.strip().startswith("Atoms")) + 1
        values = np.array([line.split() for line in lines[start:] if line.strip()], dtype=float)
        if values.size:
            rows.append(values)
    data = np.concatenate(rows) if rows else np.zeros((0, 7))
    radius = data[:, 2] / 2.0
    mass = data[:, 3] * 4.0 / 3.0 * math.pi * radius**3
    return pd.DataFrame({"id": data[:, 0].astype(np.int64), "mass_kg": mass, "radius_m": radius,
                         "x_m": data[:, 4], "y_m": data[:, 5], "z_m": data[:, 6]})  # fmt: skip


@dataclass
class EnergyFrame:
    """What the meter keeps of one energy frame: per element (atom row) the power of every channel
    (W), the pair and wall totals (W), the energies (J), positions and radii."""

    step: int
    ids: NDArray[np.int64]
    energy: dict[str, float]
    power: dict[str, NDArray[np.float64]]  # per channel, per atom row
    contact_power: dict[str, float]  # pair / wall totals
    positions: NDArray[np.float64]
    radius: NDArray[np.float64]


def energy_frame(
    step: int,
    atoms: DumpFrame,
    pairs: NDArray,
    walls: NDArray,
    drop: NDArray | None,
    law: LinearContact,
    periodic_lengths_m: tuple[float | None, float | None, float | None],
    overlaps: OverlapMaximum,
) -> EnergyFrame:
    """One energy frame at ``step``: the atoms and the pair and wall contact arrays (columns of
    :mod:`cavefrag.cave.energy_dumps`), without the elements in ``drop`` and their contacts. Every
    contact's dissipation rates (:mod:`cavefrag.liggghts.dissipation`) are summed per element (a pair's
    half and half, a wall's to its element) and the frame's energies computed; the contacts' overlaps
    go into ``overlaps``."""
    ids = atoms.column("id").astype(np.int64)
    radius, mass = atoms.column("radius"), atoms.column("mass")
    x = atoms.columns_of("x", "y", "z")
    v, w = atoms.columns_of("vx", "vy", "vz"), atoms.columns_of("omegax", "omegay", "omegaz")
    f, t = atoms.columns_of("fx", "fy", "fz"), atoms.columns_of("tqx", "tqy", "tqz")
    lookup = np.full(
        int(max(ids.max(initial=0), pairs[:, :2].max(initial=0), walls[:, 8].max(initial=0))) + 1, -1
    )
    lookup[ids] = np.arange(ids.size)
    i, j = lookup[pairs[:, 0].astype(np.int64)], lookup[pairs[:, 1].astype(np.int64)]
    k = lookup[walls[:, 8].astype(np.int64)]
    if np.any(i < 0) or np.any(j < 0) or np.any(k < 0):
        raise ValueError(f"energy frame at step {step}: a contact names an element missing from the atoms")
    keep = np.ones(ids.size, dtype=bool) if drop is None else ~np.isin(ids, drop)
    pair_keep, wall_keep = keep[i] & keep[j], keep[k]
    i, j, pairs, k, walls = i[pair_keep], j[pair_keep], pairs[pair_keep], k[wall_keep], walls[wall_keep]
    overlaps.add(step, pair_overlap_ratio(pairs[:, 6], radius[i], radius[j]),
                 wall_overlap_ratio(walls[:, 12], radius[k]))  # fmt: skip
    vh, wh = half_step_velocities(v, w, f, t, mass, radius, law.timestep_s)
    pr = pair_rates(law, i, j, pairs[:, 3:6], pairs[:, 6], x, v, vh, w, wh, radius, mass,
                    periodic_lengths_m)  # fmt: skip
    wr = wall_rates(law, k, walls[:, 0:3], walls[:, 9:12], walls[:, 12], x, v, vh, w, wh, radius, mass)
    power = {}
    for channel in CHANNELS:
        pair_w, wall_w = getattr(pr, f"{channel}_w"), getattr(wr, f"{channel}_w")
        power[channel] = (
            np.bincount(i, 0.5 * pair_w, ids.size)
            + np.bincount(j, 0.5 * pair_w, ids.size)
            + np.bincount(k, wall_w, ids.size)
        )
    inertia = 0.4 * mass * radius**2
    energy = {
        "kinetic": float(0.5 * np.sum(mass[keep] * np.sum(v[keep] ** 2, axis=1))
                         + 0.5 * np.sum(inertia[keep] * np.sum(w[keep] ** 2, axis=1))),
        "potential": float(np.sum(mass[keep] * STANDARD_GRAVITY_M_S2 * x[keep, 2])),
        "elastic": float(pr.elastic_j.sum() + wr.elastic_j.sum()),
    }  # fmt: skip
    contact = {"pair": float(pr.total_w.sum()), "wall": float(wr.total_w.sum())}
    return EnergyFrame(
        step, ids[keep], energy, {c: p[keep] for c, p in power.items()}, contact, x[keep], radius[keep]
    )


def top_up_energy(
    layers: pd.DataFrame,
    before: EnergyFrame,
    now_ids: NDArray[np.int64],
    periodic_lengths_m: tuple[float | None, float | None, float | None],
    kn_n_per_m: float,
) -> tuple[float, float]:
    """Potential energy of the top-up elements of ``layers`` (:func:`read_layers`) new in ``now_ids``
    (at their data-file positions) and the elastic energy of their overlaps with the column of
    ``before`` (normal stiffness ``kn_n_per_m``)."""
    new = layers[layers["id"].isin(np.setdiff1d(now_ids, before.ids))]
    if new.empty:
        return 0.0, 0.0
    potential = float(np.sum(new["mass_kg"] * STANDARD_GRAVITY_M_S2 * new["z_m"]))
    lengths = [length if length else 0.0 for length in periodic_lengths_m]
    pos = np.vstack([before.positions, new[["x_m", "y_m", "z_m"]].to_numpy()])
    rad = np.concatenate([before.radius, new["radius_m"].to_numpy()])
    shift = pos.min(axis=0)
    box = [lengths[a] if lengths[a] else 1e12 for a in range(3)]
    wrapped = pos - shift
    for axis in range(3):
        if lengths[axis]:
            wrapped[:, axis] = np.mod(wrapped[:, axis], lengths[axis])
    tree = cKDTree(wrapped, boxsize=box)
    pairs = tree.query_pairs(2.0 * float(rad.max()), output_type="ndarray")
    n_old = before.ids.size
    pairs = pairs[(pairs[:, 0] >= n_old) | (pairs[:, 1] >= n_old)]
    if pairs.size == 0:
        return potential, 0.0
    d = wrapped[pairs[:, 0]] - wrapped[pairs[:, 1]]
    for axis in range(3):
        if lengths[axis]:
            d[:, axis] -= lengths[axis] * np.round(d[:, axis] / lengths[axis])
    overlap = np.maximum(rad[pairs[:, 0]] + rad[pairs[:, 1]] - np.linalg.norm(d, axis=1), 0.0)
    return potential, float(0.5 * kn_n_per_m * np.sum(overlap**2))
