"""Local deformation of the DEM packing between two samples: deformation gradients and strain increments.

Definitions (positions in m, box axis-aligned with per-axis periodic flags; a cave sector is periodic in x
and y and bounded in z):

* Minimum image: along a periodic axis of length L a separation d is replaced by d − L·round(d/L).
* Neighbours of element i: its ``n_neighbours`` nearest other elements in the first sample (periodic
  images included), found with :class:`scipy.spatial.cKDTree`.
* d0_ij = minimum-image(x0_j − x0_i); u_i = minimum-image(x1_i − x0_i) (each element moves less than half
  a box length between samples); d1_ij = d0_ij + u_j − u_i.
* Best-fit deformation gradient (Falk & Langer 1998; OVITO's atomic strain):
  F_i = argmin_F Σ_j |F d0_ij − d1_ij|² = (Σ_j d1_ij d0_ijᵀ)(Σ_j d0_ij d0_ijᵀ)⁻¹.
  It is exact (to round-off) for an affine motion compatible with the periodic box. With a fixed periodic
  box such a motion only has gradients along the bounded axes (for x, y periodic: ∂u/∂z).
* Green–Lagrange strain E = ½(FᵀF − I); its deviator E_dev = E − tr(E)/3 · I.
* Shear strain Γ of an interval: the amount of simple shear with the same first invariant of the
  isochoric right Cauchy–Green tensor C̄ = J^(−2/3) FᵀF (J = det F), Γ = √(tr C̄ − 3) — exact for a
  simple shear of any amount, λ − 1/λ for a pure shear of stretch λ, 0 for a rotation or an isotropic
  stretch, and √(2 E_dev:E_dev) to first order.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

#: F is flagged invalid (and set to I) where cond(Σ d0 d0ᵀ) = λ_max/λ_min exceeds this: the neighbour
#: cloud is then thinner than 1 % of its width in some direction (nearly coplanar or collinear).
MAX_CONDITION = 1.0e4
SHEAR_STRAIN_MEASURE = (
    "gamma: sum over strain intervals of sqrt(tr(J^(-2/3) F^T F) - 3), the amount of simple shear with "
    "the same isochoric deformation invariant (exact for simple shear), F the least-squares deformation "
    "gradient of the element's nearest neighbours over the interval (I if ill-conditioned or det F <= 0)"
)
"""The strain measure in words: written into the histories file and part of the histories key."""


def check_periodic(periodic: Sequence[bool]) -> NDArray[np.bool_]:
    """The periodic flags as a boolean array (3,); ValueError unless exactly 3 booleans."""
    flags = tuple(periodic)
    if len(flags) != 3 or not all(isinstance(p, bool | np.bool_) for p in flags):
        raise ValueError(f"periodic must be 3 booleans (x, y, z), got {periodic!r}")
    return np.array(flags, dtype=bool)


def check_box(box_lo_m: ArrayLike, box_hi_m: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(lo, hi)`` as float arrays (3,); ValueError unless finite with hi > lo on every axis."""
    lo = np.asarray(box_lo_m, dtype=float)
    hi = np.asarray(box_hi_m, dtype=float)
    if lo.shape != (3,) or hi.shape != (3,):
        raise ValueError(f"box_lo_m and box_hi_m must have shape (3,), got {lo.shape} and {hi.shape}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        raise ValueError(f"box_hi_m must be finite and > box_lo_m on every axis, got lo {lo} and hi {hi}")
    return lo, hi


def _positions(name: str, values: ArrayLike) -> NDArray[np.float64]:
    x = np.asarray(values, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must be finite")
    return x


def minimum_image(d: ArrayLike, box_length_m: ArrayLike, periodic: Sequence[bool]) -> NDArray[np.float64]:
    """Separations ``d`` (..., 3) wrapped to the nearest image, d − L·round(d/L), along periodic axes."""
    vec = np.asarray(d, dtype=float)
    length = np.asarray(box_length_m, dtype=float)
    flags = check_periodic(periodic)
    if vec.shape[-1:] != (3,):
        raise ValueError(f"d must have shape (..., 3), got {vec.shape}")
    if length.shape != (3,) or not np.all(length[flags] > 0.0):
        raise ValueError(f"box_length_m must have shape (3,) and be > 0 on periodic axes, got {length}")
    shift = np.where(flags, length * np.round(vec / np.where(flags, length, 1.0)), 0.0)
    return vec - shift


def neighbour_indices(
    x0: ArrayLike, box_lo_m: ArrayLike, box_hi_m: ArrayLike, periodic: Sequence[bool], n_neighbours: int = 12
) -> NDArray[np.intp]:
    """Indices ``(n, n_neighbours)`` of each element's nearest other elements, nearest first.

    cKDTree's ``boxsize`` makes every axis periodic, so a bounded axis gets the data shifted to start at 0
    and a period B = 2·extent + 1 m: the toroidal distance min(|dz|, B − |dz|) then equals |dz| for every
    pair, and no spurious image is found. Periodic axes are wrapped into [0, L).
    """
    x = _positions("x0", x0)
    lo, hi = check_box(box_lo_m, box_hi_m)
    flags = check_periodic(periodic)
    if not isinstance(n_neighbours, int | np.integer) or n_neighbours < 3:
        raise ValueError(f"n_neighbours must be an integer ≥ 3, got {n_neighbours!r}")
    if x.shape[0] <= n_neighbours:
        raise ValueError(f"need more than n_neighbours = {n_neighbours} elements, got {x.shape[0]}")
    length = hi - lo
    wrapped = np.mod(x - lo, length)
    wrapped = np.where(wrapped >= length, 0.0, wrapped)  # mod of a tiny negative number rounds up to L
    shifted = x - x.min(axis=0)
    data = np.where(flags, wrapped, shifted)
    boxsize = np.where(flags, length, 2.0 * np.ptp(x, axis=0) + 1.0)
    _, idx = cKDTree(data, boxsize=boxsize).query(data, k=n_neighbours + 1)
    own = idx == np.arange(x.shape[0])[:, None]
    own[~own.any(axis=1), -1] = True  # coincident points: self may be missing, drop the farthest instead
    return idx[~own].reshape(x.shape[0], n_neighbours)


def deformation_gradients(
    x0: ArrayLike,
    x1: ArrayLike,
    box_lo_m: ArrayLike,
    box_hi_m: ArrayLike,
    periodic: Sequence[bool],
    n_neighbours: int = 12,
    max_condition: float = MAX_CONDITION,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Best-fit deformation gradient F ``(n, 3, 3)`` of each element from ``x0`` to ``x1``, and ``valid``.

    ``x0``, ``x1`` are ``(n, 3)`` positions of the same elements (same rows) at two samples, each wrapped
    into the box as LIGGGHTS writes them. F_i = (Σ_j d1 d0ᵀ)(Σ_j d0 d0ᵀ)⁻¹ over the neighbours j of i in
    ``x0`` (module docstring). ``valid`` is False where cond(Σ d0 d0ᵀ) > ``max_condition``; F = I there.
    """
    p0 = _positions("x0", x0)
    p1 = _positions("x1", x1)
    if p1.shape != p0.shape:
        raise ValueError(f"x1 must have the shape of x0 {p0.shape}, got {p1.shape}")
    if not max_condition > 1.0:
        raise ValueError(f"max_condition must be > 1, got {max_condition!r}")
    lo, hi = check_box(box_lo_m, box_hi_m)
    length = hi - lo
    idx = neighbour_indices(p0, lo, hi, periodic, n_neighbours)
    u = minimum_image(p1 - p0, length, periodic)
    d0 = minimum_image(p0[idx] - p0[:, None, :], length, periodic)  # (n, k, 3)
    d1 = d0 + u[idx] - u[:, None, :]
    gram = np.einsum("nka,nkb->nab", d0, d0)
    cross = np.einsum("nka,nkb->nab", d1, d0)
    eig = np.linalg.eigvalsh(gram)
    valid = (eig[:, -1] > 0.0) & (eig[:, 0] * max_condition > eig[:, -1])
    f = np.broadcast_to(np.eye(3), gram.shape).copy()
    # F G = C with G symmetric  ⇔  G Fᵀ = Cᵀ
    f[valid] = np.swapaxes(np.linalg.solve(gram[valid], np.swapaxes(cross[valid], -1, -2)), -1, -2)
    return f, valid


def _gradients(f: ArrayLike) -> NDArray[np.float64]:
    array = np.asarray(f, dtype=float)
    if array.shape[-2:] != (3, 3):
        raise ValueError(f"F must have shape (..., 3, 3), got {array.shape}")
    return array


def green_lagrange_strain(f: ArrayLike) -> NDArray[np.float64]:
    """E = ½(FᵀF − I), shape ``(..., 3, 3)``."""
    grad = _gradients(f)
    return 0.5 * (np.einsum("...ki,...kj->...ij", grad, grad) - np.eye(3))


def shear_strain_increment(f: ArrayLike) -> NDArray[np.float64]:
    """Shear strain Γ = √(tr C̄ − 3), C̄ = J^(−2/3) FᵀF, of each F, shape ``(...)``; NaN where det F ≤ 0.

    Γ is the amount γ of the simple shear F = I + γ e_x⊗e_z that has the same tr C̄ (= 3 + γ²), so a
    simple shear of any amount gives exactly its γ — the shear cell's Γ = plate travel / gap — however
    large the interval; a pure shear of stretch λ gives λ − 1/λ; a rigid rotation or an isotropic
    stretch gives 0. To first order it is √(2 E_dev:E_dev) of the Green–Lagrange strain (which for a
    simple shear is γ√(1 + γ²/3): +53 % at γ = 2).
    """
    grad = _gradients(f)
    det = np.linalg.det(grad)
    with np.errstate(invalid="ignore", divide="ignore"):
        trace = np.einsum("...ki,...ki->...", grad, grad) * np.abs(det) ** (-2.0 / 3.0)
    return np.where(det > 0.0, np.sqrt(np.maximum(trace - 3.0, 0.0)), np.nan)


def volumetric_strain_increment(f: ArrayLike) -> NDArray[np.float64]:
    """Volumetric strain det F − 1 (relative volume change; negative in compaction), shape ``(...)``."""
    return np.linalg.det(_gradients(f)) - 1.0
