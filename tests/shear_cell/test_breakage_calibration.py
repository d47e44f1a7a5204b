"""ξ_B through the cave's measure: closed forms of the breakage event, the linear limit, saturation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from cavefrag.comminution.energy import kwh_per_t_from_j_per_kg
from cavefrag.shear_cell.breakage_calibration import (
    UNREACHABLE,
    LabMaterial,
    calibrate_xi,
    decay_fit,
    mean_retained,
    retained_on_largest_sieve,
    sensitivity,
)
from cavefrag.shear_cell.exponential_fit import ExponentialFit
from tests.shear_cell.cells import REPO

ORE = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["ore"]
LAB = {
    "a_pct": 62.0,
    "b_t_per_kwh": 0.9,
    "top_size_m": 4.0e-3,
    "largest_sieve_m": 2.8e-3,
    "source": "assumed",
}


def material(**changes: object) -> LabMaterial:
    return LabMaterial.from_config(LAB | changes, ORE)


def lab_rate(alpha: float, se: float = 0.0) -> ExponentialFit:
    return ExponentialFit(1.0, 0.0, alpha, se, 1.0, 0.0, 10)


def uniform_work(per_strain_j_per_kg: float, particles: int = 4, samples: int = 50, strain_end: float = 10.0):
    """Every particle takes the same specific slip work per unit strain: (strain, slip work, masses)."""
    strain = np.linspace(strain_end / samples, strain_end, samples)
    mass = np.linspace(1.0e-6, 4.0e-6, particles)
    increment = np.diff(np.concatenate([[0.0], strain]))
    return strain, np.outer(increment * per_strain_j_per_kg, mass), mass


def test_the_feed_keeps_what_the_t2_t4_power_law_does_not_pass_at_the_sieve():
    """no_t1_knot: passing at x above Y/2 is t2·(x/(Y/2))^(ln(t2/t4)/ln 2), Y the feed's geometric mean."""
    lab = material()
    energy = np.array([5.0, 50.0, 500.0])  # J/kg
    t10 = 62.0 * -np.expm1(-0.9 * kwh_per_t_from_j_per_kg(energy))
    knots = lab.breakage.t_family.knots_pct(t10) / 100.0
    t2, t4 = knots[:, 1], knots[:, 2]
    parent = math.sqrt(4.0e-3 * 2.8e-3)
    passing = t2 * (2.8e-3 / (parent / 2.0)) ** (np.log(t2 / t4) / math.log(2.0))
    np.testing.assert_allclose(retained_on_largest_sieve(energy, lab), 1.0 - passing, rtol=0, atol=1e-12)


def test_no_work_keeps_everything_and_mean_retained_weights_by_mass():
    lab = material()
    work = np.array([[0.0, 100.0], [0.0, 100.0]])  # (S, P) cumulative J/kg
    mass = np.array([3.0, 1.0])
    kept = retained_on_largest_sieve(100.0, lab)
    np.testing.assert_allclose(
        mean_retained(work, mass, 1.0, lab), [1.0, 0.75 + 0.25 * kept, 0.75 + 0.25 * kept]
    )


@pytest.mark.parametrize("alpha, tolerance", [(1.5e-5, 1e-4), (1.5e-3, 3e-3)])
def test_small_decays_give_the_linear_closed_form(alpha, tolerance):
    """⟨R⟩ ≈ 1 − s ξ c Γ for uniform work c per strain: ξ_B → α_B/(s c), s = −dR/dE at 0 (the lab's
    α_B·Γ_max ≈ 0.02 is still within 0.3 % of that limit)."""
    lab = material()
    strain, work, mass = uniform_work(4.0)
    result = calibrate_xi(strain, work, mass, lab_rate(alpha, alpha * 1e-3), lab)
    assert result.specific_work_per_strain_j_per_kg == pytest.approx(4.0, rel=1e-12)
    assert result.xi_b == pytest.approx(alpha / (sensitivity(lab) * 4.0), rel=tolerance)
    assert result.linear_xi_b == pytest.approx(alpha / (sensitivity(lab) * 4.0), rel=1e-12)
    assert result.elasticity == pytest.approx(1.0, abs=3e-3)
    assert result.xi_b_se == pytest.approx(result.xi_b * 1e-3, rel=0.05)  # α_B's 0.1 % dominates


def test_xi_b_is_inversely_proportional_to_the_lab_materials_a_times_b_for_small_decays():
    strain, work, mass = uniform_work(4.0)
    soft = calibrate_xi(strain, work, mass, lab_rate(1.5e-3), material(b_t_per_kwh=1.8)).xi_b
    hard = calibrate_xi(strain, work, mass, lab_rate(1.5e-3), material()).xi_b
    assert soft / hard == pytest.approx(0.5, rel=2e-3)


def test_a_strong_decay_is_matched_through_the_nonlinear_breakage_law():
    """Far from linear (⟨R⟩ falls by a quarter): the calibrated ξ reproduces α_B to the root's tolerance."""
    lab = material()
    strain, work, mass = uniform_work(40.0)
    result = calibrate_xi(strain, work, mass, lab_rate(0.03), lab)
    kept = mean_retained(np.cumsum(work, axis=0) / mass, mass, result.xi_b, lab)
    assert kept[-1] < 0.8
    assert decay_fit(strain, np.cumsum(work, axis=0) / mass, mass, result.xi_b, lab).rate == pytest.approx(
        0.03, rel=1e-8
    )
    assert result.fit.rate == pytest.approx(0.03, rel=1e-8)


def test_enough_energy_breaks_the_whole_feed_through_the_sieve():
    assert retained_on_largest_sieve(np.array([0.0, 1.0e4]), material()).tolist() == [1.0, 0.0]


def test_a_decay_faster_than_the_material_can_break_is_unreachable():
    lab = material()
    strain, work, mass = uniform_work(1.0)
    result = calibrate_xi(strain, work, mass, lab_rate(5.0), lab)
    assert result.flag == UNREACHABLE and math.isnan(result.xi_b)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"largest_sieve_m": 5.0e-3}, "must be below top_size_m"),
        ({"source": "guessed"}, "source must be one of"),
    ],
)
def test_bad_lab_materials_are_refused(changes, message):
    with pytest.raises(ValueError, match=message):
        material(**changes)


def test_negative_slip_work_is_refused():
    strain, work, mass = uniform_work(4.0)
    work[3, 1] = -1.0
    with pytest.raises(ValueError, match="slip_work_j must be finite and ≥ 0"):
        calibrate_xi(strain, work, mass, lab_rate(1.5e-3), material())
