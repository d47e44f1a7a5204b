"""Coulomb-limit slip-work estimator of the shear cell, in the state of the force step (docs/design.md §6).

LIGGGHTS caps the tangential history in the force step of velocity Verlet, with the positions of the
new step and the half-step velocities (``tangential_model_history.h``): a contact slides when
K_t |h_trial| > μ |F_n| and its history is then scaled to K_t |h| = μ |F_n|, F_n = k_n δ − γ_n v_n.
``compute pair/gran/local`` recomputes the force at dump time with the end-of-step velocities; that
F_n differs from the force step's by 0.1–1 %, far more than ``slip_tolerance``, and testing against it
took a quarter of the sliding contacts for stuck. So the estimator rebuilds the force step from the
atom dump (positions, end-of-step v and ω, and the forces f and torques T of that force step):

* half-step velocities as the deck integrates: sample spheres (``fix nve/sphere``)
  v − ½dt f/m and ω − ½dt T/(0.4 m r²); the moved top plate (``fix move linear V 0 NULL``) keeps its
  set vx, vy and does not spin, its vz is v_z − ½dt f_z/m; the frozen bottom plate stays at rest;
* δ from the positions (checked against the dumped ``delta``: a mislabelled column fails), the
  branch vector with the periodic minimum image, F_n and the damping rates from
  :class:`cavefrag.liggghts.contact.ContactLaw` with m* as LIGGGHTS takes it (only frozen particles
  are infinitely heavy; the top plate's spheres count with their own mass).

A contact slides when K_t |h| ≥ (1 − tol) μ |F_n| with the dumped (capped) history h. While it slides
the cap holds |h| = μ |F_n| / K_t, so of the tangential relative velocity of the contact point
v_t (rotation included) the component along ĥ stretches the history and whatever exceeds the rate
of the cap length is slip: the slip rate is ĥ·v_t − d(μ|F_n|/K_t)/dt (not below 0), and the slip
power P_c = μ |F_n| (ĥ·v_t − d(μ|F_n|/K_t)/dt). The cap rate is the backward difference to the
previous force step, rebuilt from δ_prev = δ + v_n dt and v_n,prev = v_n − a_n dt with the normal
relative acceleration a_n = 2 (v_end − v_half)·n / dt. This is the slip length per step that the
cap removes (checked against consecutive every-step frames, tests/shear_cell/test_slip_reference.py);
the plain μ |F_n| |v_t| of docs/design.md §6 ignores the change of the cap and misses ~2.5 % of the slip at
150 kPa on the CI cell (median 3–4 % per particle), as contacts slide preferentially while unloading.
The viscous dissipation rate is γ_n v_n² plus γ_t |v_t|² for sticking contacts (LIGGGHTS applies
no tangential damping to a sliding one). Plate–plate pairs are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cavefrag.liggghts.contact import effective_mass
from cavefrag.liggghts.dumps import DumpFrame
from cavefrag.shear_cell.setup import PLATE_TYPE, SAMPLE_TYPE, ShearCellSetup

INERTIA_FACTOR = 0.4
"""I = 0.4 m r² of a solid sphere (``fix nve/sphere``)."""
OVERLAP_CHECK = 1e-3
"""Largest relative difference allowed between δ from the positions and the dumped ``delta``."""


@dataclass(frozen=True)
class SlipSample:
    """Per-contact slip power at one sample (sample–sample and plate–sample contacts)."""

    i: NDArray[np.int64]  # row index of particle 1 in the atom frame
    j: NDArray[np.int64]
    power_w: NDArray[np.float64]  # P_c = μ|F_n| × slip rate when sliding, else 0
    sliding: NDArray[np.bool_]
    damping_power_w: NDArray[np.float64]  # viscous dissipation rate of the contact
    elastic_energy_j: NDArray[np.float64]  # normal spring energy + ½ K_t |history|²
    force_n: NDArray[np.float64]  # F_n of the force step (N)
    force_ratio: NDArray[np.float64]  # K_t |h| / (μ |F_n|): 1 at the cap, < 1 sticking


def half_step_velocities(
    atoms: DumpFrame, timestep_s: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(v, ω) of every atom at the half step of the dumped step's force computation."""
    types = atoms.column("type").astype(int)
    frozen = atoms.column("v_frozen") > 0.5
    mass = atoms.column("mass")
    kick = 0.5 * timestep_s / mass
    velocity = atoms.columns_of("vx", "vy", "vz").copy()
    omega = atoms.columns_of("omegax", "omegay", "omegaz").copy()
    force = atoms.columns_of("fx", "fy", "fz")
    sample = types == SAMPLE_TYPE
    velocity[sample] -= kick[sample, None] * force[sample]
    moved = (types == PLATE_TYPE) & ~frozen  # vx, vy set by fix move, vz integrated
    velocity[moved, 2] -= kick[moved] * force[moved, 2]
    inertia = INERTIA_FACTOR * mass * atoms.column("radius") ** 2
    torque = atoms.columns_of("tqx", "tqy", "tqz")
    omega[sample] -= 0.5 * timestep_s * torque[sample] / inertia[sample, None]
    return velocity, omega


def _pair_rows(atoms: DumpFrame, contacts: DumpFrame) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    ids = atoms.column("id").astype(np.int64)
    pair_ids = contacts.columns_of("id1", "id2").astype(np.int64)
    lookup = np.full(max(int(ids.max()), int(pair_ids.max(initial=0))) + 1, -1, dtype=np.int64)
    lookup[ids] = np.arange(ids.size)
    i, j = lookup[pair_ids[:, 0]], lookup[pair_ids[:, 1]]
    if np.any(i < 0) or np.any(j < 0):
        raise ValueError(f"contact dump at step {contacts.step} names atoms missing from the atom dump")
    return i, j


def slip_sample(atoms: DumpFrame, contacts: DumpFrame, setup: ShearCellSetup) -> SlipSample:
    """Coulomb-limit slip power of every contact in one sample (vectorised over contacts)."""
    i, j = _pair_rows(atoms, contacts)
    types = atoms.column("type").astype(int)
    keep = ~((types[i] == PLATE_TYPE) & (types[j] == PLATE_TYPE))
    i, j = i[keep], j[keep]
    history = contacts.columns_of("hx", "hy", "hz")[keep]
    radius = atoms.column("radius")
    pos = atoms.columns_of("x", "y", "z")
    branch = pos[i] - pos[j]
    length = atoms.box_m[:, 1] - atoms.box_m[:, 0]
    for axis in (0, 1):  # periodic x and y: minimum image
        branch[:, axis] -= length[axis] * np.round(branch[:, axis] / length[axis])
    distance = np.linalg.norm(branch, axis=1)
    normal = branch / distance[:, None]
    delta = radius[i] + radius[j] - distance
    dumped = contacts.column("delta")[keep]
    off = np.abs(delta - dumped) > OVERLAP_CHECK * np.maximum(np.abs(dumped), 1e-9 * radius[i])
    if np.any(off):
        k = int(np.argmax(off))
        raise ValueError(
            f"contact dump at step {contacts.step}: overlap {delta[k]:.6g} m from the positions of atoms "
            f"{int(atoms.column('id')[i[k]])}, {int(atoms.column('id')[j[k]])} differs from the dumped "
            f"delta {dumped[k]:.6g} m (dump columns mislabelled?)"
        )
    dt = setup.timestep_s
    velocity, omega = half_step_velocities(atoms, dt)
    acceleration = 2.0 * (atoms.columns_of("vx", "vy", "vz") - velocity) / dt  # 0 where not integrated
    arm_i, arm_j = radius[i] - 0.5 * delta, radius[j] - 0.5 * delta
    v_rel = velocity[i] - velocity[j]
    v_n = np.sum(v_rel * normal, axis=1)
    v_t = v_rel - v_n[:, None] * normal
    v_t -= np.cross(arm_i[:, None] * omega[i] + arm_j[:, None] * omega[j], normal)
    speed_t = np.linalg.norm(v_t, axis=1)
    frozen = atoms.column("v_frozen") > 0.5
    mass = atoms.column("mass")
    m_eff = effective_mass(mass[i], mass[j], frozen[i], frozen[j])
    law = setup.contact_law
    force_n = law.normal_force(radius[i], radius[j], delta, v_n, m_eff)
    cap = setup.friction * np.abs(force_n)
    kt = law.tangential_stiffness(radius[i], radius[j], delta)
    history_m = np.linalg.norm(history, axis=1)
    elastic_t = kt * history_m
    sliding = (elastic_t >= (1.0 - setup.slip_tolerance) * cap) & (cap > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(cap > 0.0, elastic_t / cap, np.inf)
        along = np.where(history_m > 0.0, np.sum(history * v_t, axis=1) / history_m, 0.0)
        a_n = np.sum((acceleration[i] - acceleration[j]) * normal, axis=1)
        delta_prev = delta + v_n * dt
        force_prev = law.normal_force(radius[i], radius[j], delta_prev, v_n - a_n * dt, m_eff)
        kt_prev = law.tangential_stiffness(radius[i], radius[j], delta_prev)
        # a contact that was not touching at the previous step had no history to cap
        cap_length_prev = np.where(delta_prev > 0.0, setup.friction * np.abs(force_prev) / kt_prev, 0.0)
        cap_rate = (cap / kt - cap_length_prev) / dt
    slip_rate = np.where(sliding, np.maximum(along - cap_rate, 0.0), 0.0)
    gamma_n, gamma_t = law.damping_coefficients(radius[i], radius[j], delta, m_eff)
    damping = gamma_n * v_n**2 + np.where(sliding, 0.0, gamma_t * speed_t**2)
    elastic = law.normal_elastic_energy(radius[i], radius[j], delta) + 0.5 * kt * history_m**2
    return SlipSample(
        i=i,
        j=j,
        power_w=cap * slip_rate,
        sliding=sliding,
        damping_power_w=damping,
        elastic_energy_j=elastic,
        force_n=force_n,
        force_ratio=ratio,
    )
