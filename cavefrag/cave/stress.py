"""Per-element Cauchy stress from LIGGGHTS ``compute stress/atom`` and its invariants.

Conventions (SI units throughout):

* A stress "6-vector" holds the symmetric tensor components in the LIGGGHTS/LAMMPS order
  ``(xx, yy, zz, xy, xz, yz)``; arrays have shape ``(..., 6)``.
* LIGGGHTS ``compute stress/atom`` returns, per atom, the stress *times a volume* (Pa·m³) with the LAMMPS
  sign convention: the pressure is P = −(s_xx + s_yy + s_zz)/(3V), so compression gives negative
  components.
* Everything returned here is the Cauchy stress in Pa with **compression positive** (soil and rock
  mechanics convention): σ = −s / (V_i/φ), V_i = 4/3 π R_i³ the element's solid volume and φ the solid
  fraction, so that V_i/φ is the element's share of the bulk volume.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.core import checks

#: Index pairs (row, column) of the six components in LIGGGHTS order xx, yy, zz, xy, xz, yz.
COMPONENTS: tuple[tuple[int, int], ...] = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def _stress6(name: str, values: ArrayLike) -> NDArray[np.float64]:
    array = np.asarray(values, dtype=float)
    if array.ndim < 1 or array.shape[-1] != 6:
        raise ValueError(f"{name} must have shape (..., 6) (xx, yy, zz, xy, xz, yz), got {array.shape}")
    return array


def element_stress_pa(stress_volume_pa_m3: ArrayLike, radius_m: ArrayLike, solid_fraction: float) -> NDArray:
    """Cauchy stress (Pa, compression positive) of each element, shape ``(n, 6)``.

    σ_i = −s_i φ / V_i with s_i the LIGGGHTS stress/atom 6-vector (Pa·m³, tension positive),
    V_i = 4/3 π R_i³ and φ the solid fraction of the packing (so V_i/φ is the bulk volume per element).
    """
    s = _stress6("stress_volume_pa_m3", stress_volume_pa_m3)
    radius = np.asarray(radius_m, dtype=float)
    phi = checks.in_range("solid_fraction", solid_fraction, 0.0, 1.0, low_open=True)
    if s.ndim != 2:
        raise ValueError(f"stress_volume_pa_m3 must have shape (n, 6), got {s.shape}")
    if radius.shape != (s.shape[0],):
        raise ValueError(f"radius_m must have shape ({s.shape[0]},) to match the stress, got {radius.shape}")
    if not np.all(np.isfinite(radius) & (radius > 0.0)):
        bad = radius[~(np.isfinite(radius) & (radius > 0.0))][0]
        raise ValueError(f"radius_m must be finite and > 0, got {float(bad)!r}")
    if not np.all(np.isfinite(s)):
        raise ValueError("stress_volume_pa_m3 must be finite")
    volume = 4.0 / 3.0 * math.pi * radius**3
    return -s * (phi / volume)[:, None]


def tensor_from_components(stress6: ArrayLike) -> NDArray[np.float64]:
    """The symmetric 3×3 tensors ``(..., 3, 3)`` of 6-vectors ``(..., 6)`` (order xx, yy, zz, xy, xz, yz)."""
    s = _stress6("stress6", stress6)
    tensor = np.empty((*s.shape[:-1], 3, 3))
    for k, (i, j) in enumerate(COMPONENTS):
        tensor[..., i, j] = s[..., k]
        tensor[..., j, i] = s[..., k]
    return tensor


def mean_stress_pa(stress6: ArrayLike) -> NDArray[np.float64]:
    """Mean stress p = (σxx + σyy + σzz)/3, shape ``(...)``.

    This is also Hardin's (1985) octahedral normal stress σ_oct (the normal stress on the octahedral
    planes equals the mean of the principal stresses). With compression-positive input it is positive in
    compression.
    """
    s = _stress6("stress6", stress6)
    return (s[..., 0] + s[..., 1] + s[..., 2]) / 3.0


def second_deviatoric_invariant_pa2(stress6: ArrayLike) -> NDArray[np.float64]:
    """J2 = ½ s:s of the deviator, from components (Pa²):

    J2 = [(σxx − σyy)² + (σyy − σzz)² + (σzz − σxx)²]/6 + σxy² + σxz² + σyz².
    """
    s = _stress6("stress6", stress6)
    normal = (s[..., 0] - s[..., 1]) ** 2 + (s[..., 1] - s[..., 2]) ** 2 + (s[..., 2] - s[..., 0]) ** 2
    return normal / 6.0 + s[..., 3] ** 2 + s[..., 4] ** 2 + s[..., 5] ** 2


def octahedral_shear_stress_pa(stress6: ArrayLike) -> NDArray[np.float64]:
    """Octahedral shear stress τ_oct = ⅓ √((σ1−σ2)² + (σ2−σ3)² + (σ3−σ1)²) = √(2 J2 / 3), shape ``(...)``.

    Computed from the components through J2 (:func:`second_deviatoric_invariant_pa2`), without an
    eigen-decomposition.
    """
    return np.sqrt(2.0 / 3.0 * second_deviatoric_invariant_pa2(stress6))


def principal_stresses_pa(stress6: ArrayLike) -> NDArray[np.float64]:
    """Principal stresses σ1 ≥ σ2 ≥ σ3 (``numpy.linalg.eigvalsh``, sorted descending), shape ``(..., 3)``."""
    return np.linalg.eigvalsh(tensor_from_components(stress6))[..., ::-1]
