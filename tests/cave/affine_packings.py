"""Packings and affine motions of them, the inputs of the strain and history tests
(``tests/cave/test_kinematics.py``, ``tests/cave/sheared_samples.py``): a jittered cubic lattice in a
box, a homogeneous gradient applied to it and wrapped along the periodic axes as LIGGGHTS wraps
positions, a simple shear, and the boundary flags of the cave box and of a box walled all round."""

from __future__ import annotations

import numpy as np

SPACING = 2.0
CAVE = (True, True, False)  # periodic x, y; fixed z
BOUNDED = (False, False, False)


def packing(nx=16, ny=16, nz=8, seed=0):
    """Jittered cubic lattice (~2000 elements) in a box whose lattice is shifted across the x, y seams."""
    rng = np.random.default_rng(seed)
    grid = np.indices((nx, ny, nz)).reshape(3, -1).T
    x = (grid + 0.5 + rng.uniform(-0.25, 0.25, grid.shape)) * SPACING
    lo, hi = np.zeros(3), np.array([nx, ny, nz]) * SPACING
    x[:, :2] = np.mod(x[:, :2] + rng.uniform(0.0, SPACING * nx, 2), hi[:2])  # no lattice plane on the seam
    return x, lo, hi


def deform(x0, grad, centre, lo, hi, periodic, translation=(0.0, 0.0, 0.0)):
    """x1 = x0 + (L − I)(x0 − c) + t, wrapped back into the box along periodic axes as LIGGGHTS does."""
    x1 = x0 + (x0 - centre) @ (grad - np.eye(3)).T + np.asarray(translation)
    flags = np.array(periodic)
    wrapped = lo + np.mod(x1 - lo, hi - lo)
    return np.where(flags, wrapped, x1)


def simple_shear(gamma, i=0, j=2):
    grad = np.eye(3)
    grad[i, j] = gamma
    return grad
