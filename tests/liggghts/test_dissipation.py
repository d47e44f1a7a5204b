"""Per-contact dissipation rates against closed forms of single contacts (the cave's energy budget
checks them against LIGGGHTS itself: tests/cave/test_cave_liggghts.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cavefrag.liggghts.dissipation import LinearContact, half_step_velocities, pair_rates, wall_rates

LAW = LinearContact(
    kn_n_per_m=2.0e8, kt_n_per_m=1.4e8, gamman_per_s=70.0, gammat_per_s=70.0, friction=0.6,
    rolling_friction=0.1, timestep_s=1.0e-3,
)  # fmt: skip
RADIUS, MASS = np.array([1.5, 1.5]), np.array([4.0e4, 4.0e4])
NO_PERIODIC = (None, None, None)


def two_spheres(overlap, v_rel, history=(0.0, 0.0, 0.0)):
    """Sphere 0 above sphere 1 (normal +z), sphere 0 moving with ``v_rel``; half step = end of step."""
    omega = np.zeros((2, 3))
    x = np.array([[0.0, 0.0, 3.0 - overlap], [0.0, 0.0, 0.0]])
    v = np.array([v_rel, [0.0, 0.0, 0.0]], dtype=float)
    args = (np.array([0]), np.array([1]), np.array([history], dtype=float), np.array([overlap]), x, v, v,
            omega, omega, RADIUS, MASS, NO_PERIODIC)  # fmt: skip
    return pair_rates(LAW, *args)


def test_normal_damping_of_an_approaching_contact():
    rates = two_spheres(0.002, [0.0, 0.0, -0.3])
    m_eff = 2.0e4
    assert rates.damping_w[0] == pytest.approx(70.0 * m_eff * 0.3**2, rel=1e-12)
    assert rates.slip_w[0] == 0.0 and rates.rolling_w[0] == 0.0
    assert rates.elastic_j[0] == pytest.approx(0.5 * 2.0e8 * 0.002**2, rel=1e-12)


def test_sliding_contact_dissipates_mu_fn_times_the_slip_speed():
    """At the cap (K_t|h| = μF_n) and moving along h with a steady overlap: P = μ F_n |v_t|; no
    tangential damping while sliding."""
    overlap, speed = 0.002, 0.2
    cap = 0.6 * 2.0e8 * overlap
    history = np.array([cap / 1.4e8, 0.0, 0.0])
    rates = two_spheres(overlap, [speed, 0.0, 0.0], history=history)
    assert rates.slip_w[0] == pytest.approx(cap * speed, rel=1e-9)
    assert rates.damping_w[0] == pytest.approx(0.0, abs=1e-9)
    # moving against the history unloads the spring: no slip
    assert two_spheres(overlap, [-speed, 0.0, 0.0], history=history).slip_w[0] == 0.0


def test_sticking_contact_damps_its_tangential_speed():
    overlap, speed = 0.002, 0.05
    history = np.array([1.0e-4, 0.0, 0.0])  # K_t|h| = 1.4e4 N, far below μF_n = 2.4e5 N
    rates = two_spheres(overlap, [speed, 0.0, 0.0], history=history)
    assert rates.slip_w[0] == 0.0
    assert rates.damping_w[0] == pytest.approx(70.0 * 2.0e4 * speed**2, rel=1e-12)


def test_rolling_friction_of_a_relative_spin():
    """cdt: torque μ_r K_n δ r* along the relative spin, normal part removed; power = torque · ω_rel."""
    overlap = 0.002
    omega = np.array([[0.4, 0.0, 0.3], [0.0, 0.0, 0.0]])  # z is the contact normal: no torsion torque
    x = np.array([[0.0, 0.0, 3.0 - overlap], [0.0, 0.0, 0.0]])
    still = np.zeros((2, 3))
    rates = pair_rates(LAW, np.array([0]), np.array([1]), np.zeros((1, 3)), np.array([overlap]), x,
                       still, still, omega, omega, RADIUS, MASS, NO_PERIODIC)  # fmt: skip
    torque = 0.1 * 2.0e8 * overlap * 0.75
    assert rates.rolling_w[0] == pytest.approx(torque * (0.5**2 - 0.3**2) / 0.5, rel=1e-12)


def test_power_uses_end_of_step_velocities():
    """A chattering spin (end-of-step ω ≈ 0 between two half steps of opposite sign) dissipates almost
    nothing, though the half-step spin is large."""
    overlap = 0.002
    x = np.array([[0.0, 0.0, 3.0 - overlap], [0.0, 0.0, 0.0]])
    still = np.zeros((2, 3))
    half = np.array([[0.5, 0.0, 0.0], [0.0, 0.0, 0.0]])
    end = np.array([[1.0e-6, 0.0, 0.0], [0.0, 0.0, 0.0]])
    rates = pair_rates(LAW, np.array([0]), np.array([1]), np.zeros((1, 3)), np.array([overlap]), x,
                       still, still, end, half, RADIUS, MASS, NO_PERIODIC)  # fmt: skip
    assert rates.rolling_w[0] == pytest.approx(0.1 * 2.0e8 * overlap * 0.75 * 1.0e-6, rel=1e-9)


def test_wall_contact_is_the_same_law_with_a_static_wall():
    overlap, speed = 0.003, 0.1
    x = np.array([[0.0, 0.0, 1.5 - overlap]])
    v = np.array([[speed, 0.0, 0.0]])
    cap = 0.6 * 2.0e8 * overlap
    rates = wall_rates(LAW, np.array([0]), np.array([[0.0, 0.0, 0.0]]), np.array([[cap / 1.4e8, 0, 0]]),
                       np.array([overlap]), x, v, v, np.zeros((1, 3)), np.zeros((1, 3)), RADIUS[:1],
                       MASS[:1])  # fmt: skip
    assert rates.slip_w[0] == pytest.approx(cap * speed, rel=1e-9)


def test_not_touching_rows_have_no_rates():
    rates = two_spheres(-0.001, [0.0, 0.0, -0.3])
    assert rates.damping_w[0] == rates.slip_w[0] == rates.rolling_w[0] == rates.elastic_j[0] == 0.0


def test_half_step_velocities_undo_the_last_half_kick():
    v, w = np.array([[1.0, 2.0, 3.0]]), np.array([[0.1, 0.2, 0.3]])
    f, t = np.array([[4.0e4, 0.0, -8.0e4]]), np.array([[0.0, 9.0e4, 0.0]])
    vh, wh = half_step_velocities(v, w, f, t, np.array([4.0e4]), np.array([1.5]), 1.0e-3)
    np.testing.assert_allclose(vh, [[1.0 - 0.5e-3, 2.0, 3.0 + 1.0e-3]], rtol=1e-14)
    inertia = 0.4 * 4.0e4 * 1.5**2
    np.testing.assert_allclose(wh, [[0.1, 0.2 - 0.5e-3 * 9.0e4 / inertia, 0.3]], rtol=1e-14)
    assert math.isfinite(float(wh.sum()))
