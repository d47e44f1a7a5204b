"""The Coulomb-limit slip-power estimator on hand-made contacts (no LIGGGHTS needed).

The dumped state is the end of a velocity-Verlet step; the friction cap acted in the force step with
the half-step velocities v − ½dt f/m, ω − ½dt T/I (docs/design.md §6). The hand-made frames give forces and
torques so that the two states differ, as they do in LIGGGHTS. While a contact slides its history
is held at the cap length μ|F_n|/K_t, so its slip rate is ĥ·v_t minus the rate of that length.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cavefrag.liggghts.dumps import DumpFrame
from cavefrag.shear_cell.setup import PLATE_TYPE, SAMPLE_TYPE, ShearCellSetup
from cavefrag.shear_cell.slipwork import slip_sample
from tests.shear_cell.cells import cell

R = 5e-4
M = 1e-6
BOX = np.array([[0.0, 0.008], [0.0, 0.006], [0.0, 0.02]])
COLUMNS = (
    *("id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"),
    *("omegax", "omegay", "omegaz", "tqx", "tqy", "tqz", "v_frozen"),
)


CONTACTS = ("id1", "id2", "fnx", "fny", "fnz", "ftx", "fty", "ftz", "hx", "hy", "hz", "delta")
"""Contact columns by meaning, with the end-of-step F_n that ``compute pair/gran/local`` recomputes:
it is in the frames but must not be what the sliding test uses."""


@pytest.fixture(scope="module")
def setup() -> ShearCellSetup:
    return dataclasses.replace(cell(), friction=0.5)


@pytest.fixture(scope="module")
def hertz() -> ShearCellSetup:
    return dataclasses.replace(cell(contact_model="hertz"), friction=0.5)


def atoms(rows):
    return DumpFrame(10, BOX, COLUMNS, np.array(rows, dtype=float))


def atom(ident, kind, x, v=(0, 0, 0), w=(0, 0, 0), f=(0, 0, 0), t=(0, 0, 0), y=0.003, z=0.005, **kw):
    return [ident, kind, kw.get("r", R), kw.get("m", M), x, y, z, *v, *f, *w, *t, kw.get("frozen", 0)]


def contacts(rows):
    return DumpFrame(10, BOX, CONTACTS, np.array(rows, dtype=float).reshape(-1, len(CONTACTS)))


def contact(i, j, fn, history, delta=1e-5, direction=(0, 1, 0)):
    """A contact row; the history (m) of particle i relative to j points along ``direction``."""
    unit = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    return [i, j, fn, 0, 0, 0, 0, 0, *(history * unit), delta]


def hooke_force(setup, delta, v_n, m_eff=0.5 * M):
    """F_n = K_n δ − γ_n m* v_n of hooke/stiffness (normal_model_hooke_stiffness.h)."""
    return setup.kn_n_per_m * delta - setup.gamman_per_s * m_eff * v_n


def hooke_slip_rate(setup, delta, v_n, a_n, along):
    """ĥ·v_t − d(μF_n/K_t)/dt, the cap length's rate as a difference to the previous force step
    (δ + v_n dt, v_n − a_n dt)."""
    now = setup.friction * hooke_force(setup, delta, v_n)
    before = setup.friction * hooke_force(setup, delta + v_n * setup.timestep_s, v_n - a_n * setup.timestep_s)
    return along - (now - before) / (setup.kt_n_per_m * setup.timestep_s)


def half_step_pair(setup, delta=1e-5, vn_half=-0.01, dump_excess=0.005):
    """Two sample spheres touching along x (n = +x from 2 to 1) whose end-of-step velocities differ
    from the force step's by ½dt f/m, so that the end-of-step F_n is ``dump_excess`` larger."""
    fn_half = hooke_force(setup, delta, vn_half)
    gamma = setup.gamman_per_s * 0.5 * M
    dvn = -dump_excess * fn_half / gamma  # F_n(end) − F_n(half) = −γ (vn_end − vn_half)
    fx = dvn * M / setup.timestep_s  # vn_end − vn_half = ½dt (f1 − f2)/M = dt fx / M
    kick = 0.5 * setup.timestep_s * fx / M
    v1_half, v2_half = np.array([vn_half, 0.2, 0.0]), np.zeros(3)
    x2 = 0.004
    rows = [
        atom(1, SAMPLE_TYPE, x2 + 2 * R - delta, v=v1_half + np.array([kick, 0, 0]), f=(fx, 0, 0)),
        atom(2, SAMPLE_TYPE, x2, v=v2_half - np.array([kick, 0, 0]), f=(-fx, 0, 0)),
    ]
    return rows, fn_half, fn_half * (1 + dump_excess), v1_half - v2_half, 2 * fx / M


def test_the_sliding_test_uses_the_force_step_normal_force(setup):
    """A contact at the cap of the force step slides although the dumped F_n is 0.5 % larger."""
    rows, fn_half, fn_dump, v_half, a_n = half_step_pair(setup)
    capped_history = setup.friction * fn_half / setup.kt_n_per_m
    sample = slip_sample(atoms(rows), contacts([contact(1, 2, fn_dump, capped_history)]), setup)
    assert sample.sliding.tolist() == [True]
    assert sample.force_n[0] == pytest.approx(fn_half, rel=1e-9)
    assert sample.force_ratio[0] == pytest.approx(1.0, abs=1e-9)
    rate = hooke_slip_rate(setup, 1e-5, v_half[0], a_n, along=v_half[1])
    assert 0.0 < rate < v_half[1]  # loading: the cap grows and takes part of v_t
    assert sample.power_w[0] == pytest.approx(setup.friction * fn_half * rate, rel=1e-6)
    damping = setup.gamman_per_s * 0.5 * M * v_half[0] ** 2  # sliding: normal damping only
    assert sample.damping_power_w[0] == pytest.approx(damping, rel=1e-6)


def test_an_unloading_sliding_contact_slips_more_than_its_tangential_speed(setup):
    x2, delta, v_n, v_t = 0.004, 1e-5, 0.01, 0.2  # separating at 1 cm/s
    frame = atoms([atom(1, 1, x2 + 2 * R - delta, v=(v_n, v_t, 0)), atom(2, 1, x2)])
    fn = hooke_force(setup, delta, v_n)
    sample = slip_sample(frame, contacts([contact(1, 2, fn, setup.friction * fn / setup.kt_n_per_m)]), setup)
    rate = hooke_slip_rate(setup, delta, v_n, 0.0, along=v_t)
    assert rate > v_t
    assert sample.power_w[0] == pytest.approx(setup.friction * fn * rate, rel=1e-6)


def test_only_the_tangential_velocity_along_the_history_slips(setup):
    """v_t across the history turns it at the cap without slip; along it, all of v_t slips."""
    x2, delta = 0.004, 1e-5
    frame = atoms([atom(1, 1, x2 + 2 * R - delta, v=(0, 0.1, 0.2)), atom(2, 1, x2)])
    fn = hooke_force(setup, delta, 0.0)
    capped = setup.friction * fn / setup.kt_n_per_m
    across = slip_sample(frame, contacts([contact(1, 2, fn, capped, direction=(0, 0, -1))]), setup)
    assert across.sliding.tolist() == [True] and across.power_w.tolist() == [0.0]
    along = slip_sample(frame, contacts([contact(1, 2, fn, capped, direction=(0, 1, 2))]), setup)
    assert along.power_w[0] == pytest.approx(setup.friction * fn * math.hypot(0.1, 0.2), rel=1e-9)


def test_sliding_contact_across_the_periodic_boundary_includes_rotation(setup):
    # particle 1 near x = 0, particle 2 near x = L: they touch through the periodic x boundary
    gap = 2 * R - 1e-5
    frame = atoms([atom(1, 1, 0.0002, v=(0, 0, 0.3)), atom(2, 1, 0.008 + 0.0002 - gap, w=(0.0, 100.0, 0.0))])
    fn = hooke_force(setup, 1e-5, 0.0)
    # branch 2 -> 1 is +x (minimum image); v_rel = v1 - v2 - (R2 ω2) × n with n = +x
    arm = R - 0.5e-5
    v_rel = np.array([0, 0, 0.3]) - np.cross(arm * np.array([0, 100.0, 0]), [1.0, 0, 0])
    history = contact(1, 2, fn, setup.friction * fn / setup.kt_n_per_m, direction=v_rel)
    sample = slip_sample(frame, contacts([history]), setup)
    assert sample.sliding.tolist() == [True]
    assert sample.power_w[0] == pytest.approx(setup.friction * fn * np.linalg.norm(v_rel[1:]), rel=1e-6)


def test_spin_is_taken_at_the_half_step(setup):
    """ω − ½dt T/I, I = 0.4 m r² (fix nve/sphere), enters the contact-point velocity."""
    gap = 2 * R - 1e-5
    torque = (0.0, 2e-7, 0.0)
    frame = atoms([atom(1, 1, 0.003 + gap), atom(2, 1, 0.003, w=(0.0, 100.0, 0.0), t=torque)])
    fn = hooke_force(setup, 1e-5, 0.0)
    capped = contact(1, 2, fn, setup.friction * fn / setup.kt_n_per_m, direction=(0, 0, 1))
    sample = slip_sample(frame, contacts([capped]), setup)
    omega_half = 100.0 - 0.5 * setup.timestep_s * torque[1] / (0.4 * M * R**2)
    expected = setup.friction * fn * (R - 0.5e-5) * abs(omega_half)
    assert sample.power_w[0] == pytest.approx(expected, rel=1e-6)


def test_sticking_contact_does_no_slip_work(setup):
    frame = atoms([atom(1, 1, 0.002, v=(0, 0, 0.3)), atom(2, 1, 0.002 + 2 * R - 1e-5)])
    fn = hooke_force(setup, 1e-5, 0.0)
    sample = slip_sample(
        frame, contacts([contact(1, 2, fn, 0.5 * setup.friction * fn / setup.kt_n_per_m)]), setup
    )
    assert sample.sliding.tolist() == [False]
    assert sample.power_w.tolist() == [0.0]
    assert sample.damping_power_w[0] > 0.0  # a sticking contact with relative motion is damped


def test_damping_with_the_moved_plate_uses_the_reduced_mass(setup):
    """Only the frozen bottom plate is infinitely heavy for LIGGGHTS (pair_gran_base.h); the top
    plate moves at V in x (its vx is set, not integrated) and is integrated in z."""
    plate_mass = 3 * M
    vz, fz = -0.02, 1e-4  # the plate's end-of-step z velocity and force: half-step vz − ½dt fz/m
    z_plate = 0.005 + 2 * R - 1e-5
    top = atom(1, PLATE_TYPE, 0.003, v=(0.25, 0, vz), f=(0.3, 0, fz), z=z_plate, m=plate_mass)
    bottom = atom(3, PLATE_TYPE, 0.006, z=0.005 - 2 * R + 1e-5, m=plate_mass, frozen=1)
    sample_atom = atom(2, SAMPLE_TYPE, 0.003)
    sample_below = atom(4, SAMPLE_TYPE, 0.006)
    fn = setup.kn_n_per_m * 1e-5
    stuck = 0.1 * setup.friction * fn / setup.kt_n_per_m
    frame = atoms([top, sample_atom, bottom, sample_below])
    sample = slip_sample(frame, contacts([contact(1, 2, fn, stuck), contact(3, 4, fn, stuck)]), setup)
    vz_half = vz - 0.5 * setup.timestep_s * fz / plate_mass
    reduced = plate_mass * M / (plate_mass + M)
    expected_top = setup.gamman_per_s * reduced * (vz_half**2 + 0.25**2)  # normal + stuck tangential
    assert sample.damping_power_w[0] == pytest.approx(expected_top, rel=1e-9)
    assert sample.damping_power_w[1] == 0.0  # the frozen plate and a resting particle: no motion


def test_plate_plate_pairs_are_dropped_and_unknown_atoms_refused(setup):
    step = 2 * R - 1e-5
    frame = atoms([atom(1, 2, 0.001), atom(2, 2, 0.001 + step), atom(3, 1, 0.001 + 2 * step)])
    sample = slip_sample(frame, contacts([contact(1, 2, 0.01, 1.0), contact(2, 3, 0.01, 1.0)]), setup)
    assert sample.i.size == 1
    with pytest.raises(ValueError, match="missing from the atom dump"):
        slip_sample(frame, contacts([contact(1, 9, 0.01, 1.0)]), setup)


def test_an_overlap_that_the_positions_do_not_give_is_refused(setup):
    """The dumped delta must be the overlap of the atoms' positions: else the columns are mislabelled."""
    frame = atoms([atom(1, 1, 0.002), atom(2, 1, 0.002 + 2 * R - 1e-5)])
    with pytest.raises(ValueError, match="differs from the dumped delta"):
        slip_sample(frame, contacts([contact(1, 2, 0.01, 1e-6, delta=2e-5)]), setup)


def test_hertz_force_step_normal_force_and_damping(hertz):
    """Hertz (normal_model_hertz.h): F_n = 4/3 Y* sqrt(R* δ) δ − γ_n v_n with
    γ_n = −2 sqrt(5/6) β sqrt(2 Y* sqrt(R* δ) m*), β = ln e / sqrt(ln² e + π²); K_t = 8 G* sqrt(R* δ)."""
    y_eff = hertz.youngs_modulus_pa / (2 * (1 - hertz.poisson_ratio**2))
    g_eff = hertz.youngs_modulus_pa / (4 * (2 - hertz.poisson_ratio) * (1 + hertz.poisson_ratio))
    beta = math.log(hertz.restitution) / math.sqrt(math.log(hertz.restitution) ** 2 + math.pi**2)

    def gamma_n(delta):
        return -2 * math.sqrt(5 / 6) * beta * math.sqrt(2 * y_eff * math.sqrt(0.5 * R * delta) * 0.5 * M)

    def force(delta, v_n):
        return 4 / 3 * y_eff * math.sqrt(0.5 * R * delta) * delta - gamma_n(delta) * v_n

    def stiffness_t(delta):
        return 8 * g_eff * math.sqrt(0.5 * R * delta)

    delta, vn_half, v_t = 2e-5, -0.01, 0.2
    fn_half, kt = force(delta, vn_half), stiffness_t(delta)
    x2 = 0.004
    rows = [atom(1, 1, x2 + 2 * R - delta, v=(vn_half, v_t, 0)), atom(2, 1, x2)]
    dumped = 1.004 * fn_half  # as if recomputed with other velocities
    capped = contact(1, 2, dumped, hertz.friction * fn_half / kt, delta)
    sample = slip_sample(atoms(rows), contacts([capped]), hertz)
    assert sample.sliding.tolist() == [True]
    assert sample.force_n[0] == pytest.approx(fn_half, rel=1e-9)
    before = delta + vn_half * hertz.timestep_s
    cap_rate = (
        hertz.friction * (fn_half / kt - force(before, vn_half) / stiffness_t(before)) / hertz.timestep_s
    )
    assert sample.power_w[0] == pytest.approx(hertz.friction * fn_half * (v_t - cap_rate), rel=1e-6)
    assert sample.damping_power_w[0] == pytest.approx(gamma_n(delta) * vn_half**2, rel=1e-6)
