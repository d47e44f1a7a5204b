"""The gravity bound on the cave's shear work: closed-form sums on a hand-made element table."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cavefrag.cave.energy_check import shear_work_against_gravity
from cavefrag.core.constants import STANDARD_GRAVITY_M_S2


def table(stress_gamma_pa):
    radius = np.array([1.0, 1.5])
    mass = 2700.0 * 4.0 / 3.0 * math.pi * radius**3
    first = np.array([[0.0, 0.0, 50.0], [1.0, 1.0, 80.0]])
    last = np.array([[0.0, 0.0, 10.0], [1.0, 1.0, 70.0]])
    return {"mass_kg": mass, "radius_m": radius, "first_position_m": first, "last_position_m": last,
            "stress_gamma_pa": np.asarray(stress_gamma_pa, dtype=float)}  # fmt: skip


def test_sums_and_ratio_have_their_closed_forms():
    t = table([1.0e4, 3.0e4])
    out = shear_work_against_gravity(t, 0.6, np.array([True, False]))
    gravity = t["mass_kg"] * STANDARD_GRAVITY_M_S2 * np.array([40.0, 10.0])
    work = t["stress_gamma_pa"] * 4.0 / 3.0 * math.pi * t["radius_m"] ** 3 / 0.6
    assert out["gravity_release_j"] == pytest.approx(gravity.sum(), rel=1e-12)
    assert out["continuum_shear_work_j"] == pytest.approx(work.sum(), rel=1e-12)
    assert out["continuum_over_gravity"] == pytest.approx(work.sum() / gravity.sum(), rel=1e-12)
    # the drawn element alone: per kg, ∫p dΓ/ρ_bulk against g Δz
    assert out["drawn_gravity_release_j_per_kg"] == pytest.approx(STANDARD_GRAVITY_M_S2 * 40.0, rel=1e-12)
    assert out["drawn_continuum_shear_work_j_per_kg"] == pytest.approx(1.0e4 / (2700.0 * 0.6), rel=1e-12)


def test_work_above_the_release_shows_as_a_ratio_above_one():
    t = table([1.0e6, 1.0e6])
    assert shear_work_against_gravity(t, 0.6)["continuum_over_gravity"] > 1.0
    assert shear_work_against_gravity(table([0.0, 0.0]), 0.6)["continuum_over_gravity"] == 0.0
