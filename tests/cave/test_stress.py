"""Element stress from LIGGGHTS stress/atom, and its invariants, against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cavefrag.cave.stress import (
    element_stress_pa,
    mean_stress_pa,
    octahedral_shear_stress_pa,
    principal_stresses_pa,
    tensor_from_components,
)


def test_sign_convention_compression_positive():
    # LIGGGHTS: compression has a negative trace of stress*volume
    radius = np.array([1.5, 2.0])
    phi = 0.6
    p = np.array([2.0e6, 5.0e5])
    bulk_volume = 4.0 / 3.0 * math.pi * radius**3 / phi
    s = np.zeros((2, 6))
    s[:, :3] = (-p * bulk_volume)[:, None]
    sigma = element_stress_pa(s, radius, phi)
    np.testing.assert_allclose(mean_stress_pa(sigma), p, rtol=1e-14)
    assert np.all(mean_stress_pa(sigma) > 0.0)
    # the LAMMPS pressure of the same atoms, −tr(s)/(3V), is the same positive number
    np.testing.assert_allclose(-(s[:, 0] + s[:, 1] + s[:, 2]) / (3.0 * bulk_volume), p, rtol=1e-14)


def test_element_stress_scales_every_component():
    rng = np.random.default_rng(1)
    s = rng.normal(size=(5, 6)) * 1e7
    radius = rng.uniform(1.0, 2.0, 5)
    sigma = element_stress_pa(s, radius, 0.55)
    expected = -s * 0.55 / (4.0 / 3.0 * math.pi * radius[:, None] ** 3)
    np.testing.assert_allclose(sigma, expected, rtol=1e-15)


def test_hydrostatic():
    sigma = np.array([3.0, 3.0, 3.0, 0.0, 0.0, 0.0]) * 1e6
    assert mean_stress_pa(sigma) == pytest.approx(3e6, rel=1e-15)
    assert octahedral_shear_stress_pa(sigma) == 0.0
    np.testing.assert_allclose(principal_stresses_pa(sigma), [3e6, 3e6, 3e6], rtol=1e-14)


def test_uniaxial():
    s1 = 4.0e6
    sigma = np.array([0.0, 0.0, s1, 0.0, 0.0, 0.0])
    assert mean_stress_pa(sigma) == pytest.approx(s1 / 3.0, rel=1e-15)
    assert octahedral_shear_stress_pa(sigma) == pytest.approx(math.sqrt(2.0) / 3.0 * s1, rel=1e-14)
    np.testing.assert_allclose(principal_stresses_pa(sigma), [s1, 0.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("k", [3, 4, 5])
def test_pure_shear(k):
    tau = 1.5e6
    sigma = np.zeros(6)
    sigma[k] = tau
    assert mean_stress_pa(sigma) == 0.0
    # principal (τ, 0, −τ): τ_oct = ⅓√(τ² + τ² + 4τ²) = √(2/3) τ
    assert octahedral_shear_stress_pa(sigma) == pytest.approx(math.sqrt(2.0 / 3.0) * tau, rel=1e-14)
    np.testing.assert_allclose(principal_stresses_pa(sigma), [tau, 0.0, -tau], atol=1e-9)


def test_invariants_of_rotated_tensors_match_the_principal_form():
    rng = np.random.default_rng(7)
    principal = np.sort(rng.uniform(-1e6, 5e6, size=(50, 3)), axis=1)[:, ::-1]
    rot = Rotation.random(50, random_state=3).as_matrix()
    tensors = np.einsum("nij,nj,nkj->nik", rot, principal, rot)
    sigma = np.stack([tensors[:, i, j] for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))], axis=1)
    np.testing.assert_allclose(tensor_from_components(sigma), tensors, rtol=0, atol=1e-8)
    s1, s2, s3 = principal.T
    tau_closed = np.sqrt((s1 - s2) ** 2 + (s2 - s3) ** 2 + (s3 - s1) ** 2) / 3.0
    np.testing.assert_allclose(octahedral_shear_stress_pa(sigma), tau_closed, rtol=1e-12)
    np.testing.assert_allclose(mean_stress_pa(sigma), principal.mean(axis=1), rtol=1e-12, atol=1e-8)
    np.testing.assert_allclose(principal_stresses_pa(sigma), principal, rtol=0, atol=1e-8)


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="stress_volume_pa_m3"):
        element_stress_pa(np.zeros((3, 5)), np.ones(3), 0.6)
    with pytest.raises(ValueError, match="radius_m"):
        element_stress_pa(np.zeros((3, 6)), np.ones(2), 0.6)
    with pytest.raises(ValueError, match="radius_m"):
        element_stress_pa(np.zeros((2, 6)), np.array([1.0, 0.0]), 0.6)
    with pytest.raises(ValueError, match="solid_fraction"):
        element_stress_pa(np.zeros((2, 6)), np.ones(2), 0.0)
    with pytest.raises(ValueError, match="stress_volume_pa_m3"):
        element_stress_pa(np.full((2, 6), np.nan), np.ones(2), 0.6)
    with pytest.raises(ValueError, match="stress6"):
        mean_stress_pa(np.zeros(5))
