"""Coulomb-limit slip-work estimator of the shear cell (DESIGN §6).

At each sample a contact slides when K_t |history| ≥ (1 − tol) μ |F_n| (the elastic tangential force
of LIGGGHTS's ``tangential history``); its slip power is P_c = μ |F_n| |v_t,rel| with the relative
velocity at the contact point, rotation included, and the periodic minimum image for the branch
vector. Plate–plate pairs are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cavefrag.liggghts.contact import effective_mass
from cavefrag.liggghts.dumps import DumpFrame
from cavefrag.shear_cell.setup import PLATE_TYPE, ShearCellSetup


@dataclass(frozen=True)
class SlipSample:
    """Per-contact slip power at one sample (sample–sample and plate–sample contacts)."""

    i: NDArray[np.int64]  # row index of particle 1 in the atom frame
    j: NDArray[np.int64]
    power_w: NDArray[np.float64]  # P_c = μ|F_n||v_t| when sliding, else 0
    sliding: NDArray[np.bool_]
    damping_power_w: NDArray[np.float64]  # viscous dissipation rate estimate of the contact
    elastic_energy_j: NDArray[np.float64]  # ½ k_n δ² + ½ k_t |history|²


def slip_sample(atoms: DumpFrame, contacts: DumpFrame, setup: ShearCellSetup) -> SlipSample:
    """Coulomb-limit slip power of every contact in one sample (vectorised over contacts)."""
    ids = atoms.column("id").astype(np.int64)
    c = contacts.data
    pair_ids = c[:, :2].astype(np.int64)
    lookup = np.full(max(int(ids.max()), int(pair_ids.max(initial=0))) + 1, -1, dtype=np.int64)
    lookup[ids] = np.arange(ids.size)
    i, j = lookup[pair_ids[:, 0]], lookup[pair_ids[:, 1]]
    if np.any(i < 0) or np.any(j < 0):
        raise ValueError(f"contact dump at step {contacts.step} names atoms missing from the atom dump")
    types = atoms.column("type").astype(int)
    keep = ~((types[i] == PLATE_TYPE) & (types[j] == PLATE_TYPE))
    i, j, c = i[keep], j[keep], c[keep]
    radius = atoms.column("radius")
    pos = atoms.columns_of("x", "y", "z")
    vel = atoms.columns_of("vx", "vy", "vz")
    omega = atoms.columns_of("omegax", "omegay", "omegaz")
    branch = pos[i] - pos[j]
    length = atoms.box_m[:, 1] - atoms.box_m[:, 0]
    for axis in (0, 1):  # periodic x and y: minimum image
        branch[:, axis] -= length[axis] * np.round(branch[:, axis] / length[axis])
    normal = branch / np.linalg.norm(branch, axis=1)[:, None]
    delta = c[:, 11]
    arm_i, arm_j = radius[i] - 0.5 * delta, radius[j] - 0.5 * delta
    v_rel = vel[i] - vel[j] - np.cross(arm_i[:, None] * omega[i] + arm_j[:, None] * omega[j], normal)
    v_n = np.sum(v_rel * normal, axis=1)
    v_t = v_rel - v_n[:, None] * normal
    speed_t = np.linalg.norm(v_t, axis=1)
    force_n = np.linalg.norm(c[:, 2:5], axis=1)
    history = np.linalg.norm(c[:, 8:11], axis=1)
    law = setup.contact_law
    kt = law.tangential_stiffness(radius[i], radius[j], delta)
    sliding = (kt * history >= (1.0 - setup.slip_tolerance) * setup.friction * force_n) & (force_n > 0.0)
    power = np.where(sliding, setup.friction * force_n * speed_t, 0.0)
    mass = atoms.column("mass")
    # the bottom plate is frozen; the moved top plate is given its own mass (the estimate as it stood)
    m_eff = effective_mass(mass[i], mass[j], types[i] == PLATE_TYPE, types[j] == PLATE_TYPE)
    gamma = setup.gamman_per_s * m_eff
    damping = gamma * v_n**2 + np.where(sliding, 0.0, gamma * speed_t**2)
    elastic = law.normal_elastic_energy(radius[i], radius[j], delta) + 0.5 * kt * history**2
    return SlipSample(
        i=i, j=j, power_w=power, sliding=sliding, damping_power_w=damping, elastic_energy_j=elastic
    )
