"""Per-contact dissipation rates of a ``hooke/stiffness`` + ``tangential history`` + ``rolling_friction
cdt`` granular scene, from one dumped step (the cave DEM; arrays in, arrays out).

The rates are those of LIGGGHTS's force step (``normal_model_hooke_stiffness.h``,
``tangential_model_history.h``, ``rolling_model_cdt.h``), rebuilt from an atom dump with positions,
end-of-step v and ω, and the step's forces f and torques T (velocity Verlet, ``fix nve/sphere``): the
half-step velocities v − ½dt f/m and ω − ½dt T/(0.4 m r²) are those the force step used.

* **slip** (Coulomb friction): a contact slides when K_t |h| ≥ (1 − tol) μ |F_n| with the dumped
  (capped) tangential history h; the slip rate is what of the tangential contact-point velocity along
  ĥ exceeds the rate of the cap length μ|F_n|/K_t (backward difference to the previous force step,
  as in :mod:`cavefrag.shear_cell.slipwork`), and the slip power μ |F_n| × slip rate;
* **damping**: γ_n v_n² plus γ_t |v_t|² for a sticking contact (none while it slides);
* **rolling** (``cdt``): torque μ_r K_n δ r* along the relative spin with its normal part removed, so
  the power μ_r K_n δ r* (|ω_r|² − (ω_r·n)²)/|ω_r| (r* = R_i R_j/(R_i + R_j), R_i at a wall).

A wall contact (``compute wall/gran/local``: contact point, particle position, history, δ) is the same
law with a static wall (v = ω = 0, m* = m_i, spin arm R_i − δ/2). Stored elastic energy ½K_n δ² +
½K_t |h|² comes with each contact, for energy budgets. Rows with δ ≤ 0 (listed within the contact
distance but not touching) have no force and get 0.

The forces are those of the half step, but the power is taken with the *end-of-step* velocities: in
velocity Verlet the work a force of step n does on the kinetic energy over its two half kicks is
dt F_n·v_n exactly (v_n is the mean of the half-step velocities it joins), so these rates integrate to
the energy the integrator removes. With half-step velocities instead, the rolling torque — constant
in size, reversing with the spin — books up to twice its real dissipation on a chattering contact.
Checked on the CI sector: over 6 draw events the rates integrated every 5, 20 or 100 steps hold
99.4 % of the dissipation that the energy budget (gravity − ΔKE − Δelastic) gives; every 200 steps
96 %. The dumps must carry full precision (``%.17g``): with LIGGGHTS's default 6 digits the sliding
test K_t|h| ≥ μ|F_n| fails for most sliding contacts and the rates came out 1.5–2× the budget.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

INERTIA_FACTOR = 0.4
"""I = 0.4 m r² of a solid sphere (``fix nve/sphere``)."""


@dataclass(frozen=True)
class LinearContact:
    """Contact parameters (SI) of the scene: K_n, K_t (N/m), damping rates γ/m* (1/s), friction μ,
    rolling friction μ_r, the time step (s) and the sliding tolerance of K_t|h| against μ|F_n|."""

    kn_n_per_m: float
    kt_n_per_m: float
    gamman_per_s: float
    gammat_per_s: float
    friction: float
    rolling_friction: float
    timestep_s: float
    slip_tolerance: float = 1e-6


@dataclass(frozen=True)
class ContactRates:
    """Rates (W) and stored energy (J) of each contact of one kind (pair or wall) at one step."""

    slip_w: NDArray[np.float64]
    damping_w: NDArray[np.float64]
    rolling_w: NDArray[np.float64]
    elastic_j: NDArray[np.float64]

    @property
    def total_w(self) -> NDArray[np.float64]:
        return self.slip_w + self.damping_w + self.rolling_w


def half_step_velocities(
    velocity: NDArray,
    omega: NDArray,
    force: NDArray,
    torque: NDArray,
    mass: NDArray,
    radius: NDArray,
    dt: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(v, ω) at the half step of the dumped step's force computation (every atom integrated)."""
    inertia = INERTIA_FACTOR * mass * radius**2
    return velocity - 0.5 * dt * force / mass[:, None], omega - 0.5 * dt * torque / inertia[:, None]


def _rates(
    law: LinearContact,
    normal: NDArray,
    delta: NDArray,
    history: NDArray,
    half: tuple[NDArray, NDArray, NDArray],
    end: tuple[NDArray, NDArray, NDArray],
    a_rel: NDArray,
    m_eff: NDArray,
    r_eff: NDArray,
) -> ContactRates:
    """The law at each contact. ``half`` and ``end`` are (relative velocity of the centres, rotational
    part of the contact-point velocity, relative spin) at the half step (what the forces are made of)
    and at the end of the step (what they work on: velocity Verlet's work of a force over its step is
    F·v_end dt, since v_end is the mean of the two half steps it kicks); ``a_rel`` the relative
    acceleration of the centres."""
    dt = law.timestep_s

    def split(v_rel: NDArray, spin_t: NDArray) -> tuple[NDArray, NDArray]:
        v_n = np.sum(v_rel * normal, axis=1)
        return v_n, v_rel - v_n[:, None] * normal - np.cross(spin_t, normal)

    v_n, v_t = split(half[0], half[1])
    v_n_end, v_t_end = split(end[0], end[1])
    gamma_n, gamma_t = law.gamman_per_s * m_eff, law.gammat_per_s * m_eff
    force_n = law.kn_n_per_m * delta - gamma_n * v_n
    cap = law.friction * np.abs(force_n)
    history_m = np.linalg.norm(history, axis=1)
    sliding = (law.kt_n_per_m * history_m >= (1.0 - law.slip_tolerance) * cap) & (cap > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        along = np.where(history_m > 0.0, np.sum(history * v_t_end, axis=1) / history_m, 0.0)
        a_n = np.sum(a_rel * normal, axis=1)
        delta_prev = delta + v_n * dt
        force_prev = law.kn_n_per_m * delta_prev - gamma_n * (v_n - a_n * dt)
        cap_length_prev = np.where(delta_prev > 0.0, law.friction * np.abs(force_prev) / law.kt_n_per_m, 0.0)
        cap_rate = (cap / law.kt_n_per_m - cap_length_prev) / dt
    slip = np.where(sliding, cap * np.maximum(along - cap_rate, 0.0), 0.0)  # slip only dissipates
    damping = gamma_n * v_n * v_n_end + np.where(sliding, 0.0, gamma_t * np.sum(v_t * v_t_end, axis=1))
    spin = half[2]
    spin_mag = np.linalg.norm(spin, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        direction = np.where(spin_mag[:, None] > 0.0, spin / spin_mag[:, None], 0.0)
    direction -= np.sum(direction * normal, axis=1)[:, None] * normal  # no torsion torque
    torque = law.rolling_friction * law.kn_n_per_m * np.maximum(delta, 0.0) * r_eff
    rolling = torque * np.sum(direction * end[2], axis=1)
    elastic = 0.5 * law.kn_n_per_m * np.maximum(delta, 0.0) ** 2 + 0.5 * law.kt_n_per_m * history_m**2
    touching = delta > 0.0
    return ContactRates(
        slip_w=np.where(touching, slip, 0.0),
        damping_w=np.where(touching, damping, 0.0),
        rolling_w=np.where(touching, rolling, 0.0),
        elastic_j=np.where(touching, elastic, 0.0),
    )


def pair_rates(
    law: LinearContact,
    i: NDArray[np.intp],
    j: NDArray[np.intp],
    history: NDArray,
    delta: NDArray,
    positions: NDArray,
    velocity_end: NDArray,
    velocity_half: NDArray,
    omega_end: NDArray,
    omega_half: NDArray,
    radius: NDArray,
    mass: NDArray,
    periodic_lengths_m: tuple[float | None, float | None, float | None],
) -> ContactRates:
    """Rates of the pair contacts (atom rows ``i``, ``j``); the branch vector takes the minimum image
    along axes with a periodic length (None = not periodic)."""
    branch = positions[i] - positions[j]
    for axis, length in enumerate(periodic_lengths_m):
        if length:
            branch[:, axis] -= length * np.round(branch[:, axis] / length)
    distance = np.linalg.norm(branch, axis=1)
    normal = branch / distance[:, None]
    arm_i, arm_j = radius[i] - 0.5 * delta, radius[j] - 0.5 * delta
    acceleration = 2.0 * (velocity_end - velocity_half) / law.timestep_s
    m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
    r_eff = radius[i] * radius[j] / (radius[i] + radius[j])

    def state(v: NDArray, w: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        return v[i] - v[j], arm_i[:, None] * w[i] + arm_j[:, None] * w[j], w[i] - w[j]

    half, end = state(velocity_half, omega_half), state(velocity_end, omega_end)
    return _rates(law, normal, delta, history, half, end, acceleration[i] - acceleration[j], m_eff, r_eff)


def wall_rates(
    law: LinearContact,
    i: NDArray[np.intp],
    contact_point: NDArray,
    history: NDArray,
    delta: NDArray,
    positions: NDArray,
    velocity_end: NDArray,
    velocity_half: NDArray,
    omega_end: NDArray,
    omega_half: NDArray,
    radius: NDArray,
    mass: NDArray,
) -> ContactRates:
    """Rates of the contacts of atoms (rows ``i``) with static mesh walls."""
    branch = positions[i] - contact_point
    normal = branch / np.linalg.norm(branch, axis=1)[:, None]
    acceleration = 2.0 * (velocity_end - velocity_half) / law.timestep_s
    arm = radius[i] - 0.5 * delta
    half = velocity_half[i], arm[:, None] * omega_half[i], omega_half[i]
    end = velocity_end[i], arm[:, None] * omega_end[i], omega_end[i]
    return _rates(law, normal, delta, history, half, end, acceleration[i], mass[i], radius[i])
