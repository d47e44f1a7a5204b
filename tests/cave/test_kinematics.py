"""Deformation gradients and strain increments: exact for affine motions, checked against references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cavefrag.cave.kinematics import (
    deformation_gradients,
    green_lagrange_strain,
    minimum_image,
    neighbour_indices,
    shear_strain_increment,
    volumetric_strain_increment,
)
from tests.cave.affine_packings import BOUNDED, CAVE, SPACING, deform, packing, simple_shear


def seam_elements(x0, lo, hi, periodic, k=12):
    """Elements with a neighbour whose raw separation crosses a periodic seam (|Δ| > L/2)."""
    idx = neighbour_indices(x0, lo, hi, periodic, k)
    raw = np.abs(x0[idx] - x0[:, None, :])
    crosses = (raw > 0.5 * (hi - lo)) & np.array(periodic)
    return np.flatnonzero(crosses.any(axis=(1, 2)))


ROUND_OFF = 1e-7
"""Γ = √(tr C̄ − 3) of a rotation or an isotropic stretch: the square root of a round-off of ~1e-16."""


def rotation_z(deg):
    a = math.radians(deg)
    return np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])


def test_minimum_image():
    box = np.array([10.0, 10.0, 10.0])
    d = np.array([[6.0, -6.0, 6.0], [4.9, -4.9, -9.0], [15.0, 0.0, 0.0]])
    out = minimum_image(d, box, CAVE)
    np.testing.assert_allclose(out, [[-4.0, 4.0, 6.0], [4.9, -4.9, -9.0], [-5.0, 0.0, 0.0]], atol=1e-12)
    with pytest.raises(ValueError, match="periodic"):
        minimum_image(d, box, (True, True))


def brute_force_neighbours(x, lo, hi, periodic, k):
    d = minimum_image(x[None, :, :] - x[:, None, :], hi - lo, periodic)
    dist = np.linalg.norm(d, axis=2)
    np.fill_diagonal(dist, np.inf)
    return np.sort(dist, axis=1)[:, :k], dist


@pytest.mark.parametrize("periodic", [CAVE, BOUNDED, (True, True, True)])
def test_neighbours_match_brute_force(periodic):
    x, lo, hi = packing(8, 8, 5, seed=3)
    k = 12
    idx = neighbour_indices(x, lo, hi, periodic, k)
    expected, dist = brute_force_neighbours(x, lo, hi, periodic, k)
    found = np.sort(np.take_along_axis(dist, idx, axis=1), axis=1)
    np.testing.assert_allclose(found, expected, rtol=1e-12)
    assert not np.any(idx == np.arange(len(x))[:, None])
    if periodic[0]:
        assert seam_elements(x, lo, hi, periodic).size > 20


@pytest.mark.parametrize("gamma", [0.01, 0.1])
def test_simple_shear_with_wrapping(gamma):
    x0, lo, hi = packing()
    grad = simple_shear(gamma)  # x displaced by γ (z − c_z): compatible with the periodic x, y box
    x1 = deform(x0, grad, (hi + lo) / 2, lo, hi, CAVE, translation=(5.0, -7.0, 0.3))
    assert np.any(np.abs(x1 - x0)[:, :2] > 0.5 * (hi - lo)[:2])  # some positions were wrapped
    f, valid = deformation_gradients(x0, x1, lo, hi, CAVE)
    seams = seam_elements(x0, lo, hi, CAVE)
    assert valid.all() and seams.size > 100
    np.testing.assert_allclose(f, np.broadcast_to(grad, f.shape), rtol=0, atol=1e-10)
    np.testing.assert_allclose(shear_strain_increment(f), gamma, rtol=1e-9)  # exact for simple shear
    np.testing.assert_allclose(volumetric_strain_increment(f), 0.0, atol=1e-12)


def test_general_compatible_deformation_in_cave_box():
    x0, lo, hi = packing(seed=5)
    grad = np.eye(3)
    grad[:, 2] = [0.03, -0.02, 0.97]  # shear xz, yz and 3 % vertical compaction
    x1 = deform(x0, grad, (hi + lo) / 2, lo, hi, CAVE, translation=(-9.0, 4.0, -0.5))
    f, valid = deformation_gradients(x0, x1, lo, hi, CAVE, n_neighbours=8)
    assert valid.all()
    np.testing.assert_allclose(f, np.broadcast_to(grad, f.shape), rtol=0, atol=1e-10)
    np.testing.assert_allclose(volumetric_strain_increment(f), 0.97 - 1.0, rtol=1e-9)


def test_pure_shear_isotropic_compression_and_rotation_in_bounded_box():
    # a homogeneous gradient along x or y is not periodic, so these are tested with walls everywhere
    x0, lo, hi = packing(12, 12, 8, seed=2)
    centre = (hi + lo) / 2
    lam = 1.05
    cases = {
        "pure_shear": np.diag([lam, 1.0 / lam, 1.0]),
        "isotropic": 0.98 * np.eye(3),
        "rotation": rotation_z(10.0),
        "shear_xy": simple_shear(0.1, 0, 1),
    }
    gamma = {"pure_shear": lam - 1.0 / lam, "isotropic": 0.0, "rotation": 0.0, "shear_xy": 0.1}
    volume = {"pure_shear": 0.0, "isotropic": 0.98**3 - 1.0, "rotation": 0.0, "shear_xy": 0.0}
    for name, grad in cases.items():
        f, valid = deformation_gradients(x0, deform(x0, grad, centre, lo, hi, BOUNDED), lo, hi, BOUNDED)
        assert valid.all(), name
        np.testing.assert_allclose(f, np.broadcast_to(grad, f.shape), rtol=0, atol=1e-10, err_msg=name)
        np.testing.assert_allclose(shear_strain_increment(f), gamma[name], 1e-9, ROUND_OFF, err_msg=name)
        np.testing.assert_allclose(volumetric_strain_increment(f), volume[name], atol=1e-12, err_msg=name)


def test_rigid_rotation_gives_zero_shear_strain():
    rot = rotation_z(10.0) @ np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    assert np.all(shear_strain_increment(np.stack([rot, rotation_z(10.0)])) < ROUND_OFF)
    np.testing.assert_allclose(green_lagrange_strain(rot), 0.0, atol=1e-15)


def test_small_simple_shear_matches_plate_travel_over_gap():
    for gamma in (1e-3, 1e-4):
        assert shear_strain_increment(simple_shear(gamma, 1, 2)) == pytest.approx(gamma, rel=gamma**2)


@pytest.mark.parametrize("gamma", [0.5, 2.0, 5.0])
def test_large_simple_shear_is_recovered_exactly(gamma):
    """One F over a long interval: the Green–Lagrange √(2 E_dev:E_dev) gives γ√(1 + γ²/3) (+53 % at
    γ = 2); the isochoric-invariant measure gives γ, also under a superposed rotation and dilation."""
    grad = simple_shear(gamma)
    e = green_lagrange_strain(grad)
    dev = e - np.trace(e) / 3.0 * np.eye(3)
    assert math.sqrt(2.0 * np.sum(dev * dev)) == pytest.approx(gamma * math.sqrt(1.0 + gamma**2 / 3.0))
    moved = 1.1 * rotation_z(25.0) @ grad
    np.testing.assert_allclose(shear_strain_increment(np.stack([grad, moved])), gamma, rtol=1e-12)


def test_small_strain_limit_is_the_deviatoric_norm():
    rng = np.random.default_rng(4)
    for _ in range(20):
        h = 1e-5 * rng.standard_normal((3, 3))
        e = 0.5 * (h + h.T)
        dev = e - np.trace(e) / 3.0 * np.eye(3)
        expected = math.sqrt(2.0 * np.sum(dev * dev))
        assert shear_strain_increment(np.eye(3) + h) == pytest.approx(expected, rel=1e-3)


def test_inverted_gradient_has_no_strain_value():
    assert np.isnan(shear_strain_increment(np.diag([1.0, 1.0, -1.0])))


def reference_gradients(x0, x1, lo, hi, periodic, k):
    """Per-element least squares with brute-force neighbours and min-image of x1 differences."""
    _, dist = brute_force_neighbours(x0, lo, hi, periodic, k)
    length = hi - lo
    out = np.empty((len(x0), 3, 3))
    for i in range(len(x0)):
        nb = np.argsort(dist[i])[:k]
        d0 = minimum_image(x0[nb] - x0[i], length, periodic)
        d1 = minimum_image(x1[nb] - x1[i], length, periodic)
        out[i] = np.linalg.lstsq(d0, d1, rcond=None)[0].T
    return out


def test_non_affine_field_matches_per_element_least_squares():
    x0, lo, hi = packing(8, 8, 5, seed=4)
    rng = np.random.default_rng(11)
    x1 = deform(x0, simple_shear(0.05), (hi + lo) / 2, lo, hi, CAVE) + rng.normal(0.0, 0.05, x0.shape)
    x1 = np.where(np.array(CAVE), lo + np.mod(x1 - lo, hi - lo), x1)
    f, valid = deformation_gradients(x0, x1, lo, hi, CAVE)
    assert valid.all()
    np.testing.assert_allclose(f, reference_gradients(x0, x1, lo, hi, CAVE, 12), rtol=0, atol=1e-10)


def test_noise_error_shrinks_with_noise():
    x0, lo, hi = packing(seed=6)
    grad = simple_shear(0.05)
    x_aff = deform(x0, grad, (hi + lo) / 2, lo, hi, CAVE)
    noise = np.random.default_rng(8).normal(size=x0.shape)
    errors = []
    for eps in (1e-2, 1e-3, 1e-4):
        f, _ = deformation_gradients(x0, x_aff + eps * noise, lo, hi, CAVE)
        errors.append(np.max(np.abs(f - grad)))
    # F is linear in x1, so the error is exactly proportional to the noise amplitude
    np.testing.assert_allclose(errors, errors[0] * np.array([1.0, 1e-1, 1e-2]), rtol=1e-6)
    assert 0.0 < errors[2] < 1e-3


def test_coplanar_neighbours_are_invalid():
    g = np.stack(np.meshgrid(np.arange(10.0), np.arange(10.0), indexing="ij"), -1).reshape(-1, 2)
    x0 = np.column_stack([g, np.full(len(g), 3.0)])
    x1 = x0 + np.array([0.0, 0.0, 0.1]) * x0[:, :1]
    f, valid = deformation_gradients(x0, x1, np.zeros(3), np.full(3, 10.0), CAVE)
    assert not valid.any()
    np.testing.assert_array_equal(f, np.broadcast_to(np.eye(3), f.shape))
    assert np.all(shear_strain_increment(f) == 0.0)


def test_bad_input():
    x0, lo, hi = packing(4, 4, 3)
    with pytest.raises(ValueError, match="x1"):
        deformation_gradients(x0, x0[:-1], lo, hi, CAVE)
    with pytest.raises(ValueError, match="box_hi_m"):
        deformation_gradients(x0, x0, hi, lo, CAVE)
    with pytest.raises(ValueError, match="n_neighbours"):
        deformation_gradients(x0[:10], x0[:10], lo, hi, CAVE, n_neighbours=12)
    with pytest.raises(ValueError, match="x0"):
        deformation_gradients(np.full_like(x0, np.nan), x0, lo, hi, CAVE)


def test_ovito_atomic_strain_oracle():
    pytest.importorskip("ovito")
    from ovito.data import DataCollection, Particles, SimulationCell
    from ovito.modifiers import AtomicStrainModifier
    from ovito.pipeline import Pipeline, StaticSource

    x0, lo, hi = packing(10, 10, 6, seed=9)
    grad = np.eye(3)
    grad[:, 2] = [0.08, 0.03, 0.99]
    x1 = deform(x0, grad, (hi + lo) / 2, lo, hi, CAVE, translation=(6.0, 3.0, 0.0))

    def collection(x):
        data = DataCollection()
        cell = SimulationCell(pbc=CAVE)
        cell[...] = np.column_stack([np.diag(hi - lo), lo])
        data.objects.append(cell)
        particles = Particles(count=len(x))
        particles.create_property("Position", data=x)
        data.objects.append(particles)
        return data

    pipeline = Pipeline(source=StaticSource(data=collection(x1)))
    modifier = AtomicStrainModifier(cutoff=1.6 * SPACING, output_deformation_gradients=True)
    modifier.reference = StaticSource(data=collection(x0))
    pipeline.modifiers.append(modifier)
    out = pipeline.compute().particles
    f_ovito = np.asarray(out["Deformation Gradient"]).reshape(-1, 3, 3).transpose(0, 2, 1)  # column-major
    f, valid = deformation_gradients(x0, x1, lo, hi, CAVE)
    assert valid.all()
    np.testing.assert_allclose(f, f_ovito, rtol=0, atol=1e-9)
    # OVITO's von Mises shear strain is √J2(E); γ_eq = √(2 E_dev:E_dev) = 2 √J2(E)
    np.testing.assert_allclose(shear_strain_increment(f), 2.0 * np.asarray(out["Shear Strain"]), rtol=1e-9)
