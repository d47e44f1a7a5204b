"""Triangle meshes for LIGGGHTS walls, written as STL with meshio (never by hand).

Geometry in metres. ``sawtooth_plate`` is the rough plate of shear-cell variant A (docs/design.md §5);
``floor_with_openings`` is a flat floor with rectangular drawpoint openings for cave scenes.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import meshio
import numpy as np
from numpy.typing import NDArray


def write_stl(path: str | Path, points: NDArray[np.float64], triangles: NDArray[np.int64]) -> Path:
    """Write a triangle mesh to ASCII STL (LIGGGHTS 3.8 reads ASCII STL) via meshio."""
    points = np.asarray(points, dtype=float)
    triangles = np.asarray(triangles, dtype=np.int64)
    if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
        raise ValueError(f"mesh points must be a finite (n, 3) array, got shape {points.shape}")
    if (
        triangles.ndim != 2
        or triangles.shape[1] != 3
        or triangles.min() < 0
        or triangles.max() >= len(points)
    ):
        raise ValueError("mesh triangles must be (m, 3) indices into the points")
    area = triangle_areas(points, triangles)
    if np.any(area <= 0.0):
        raise ValueError(f"mesh has {int(np.sum(area <= 0.0))} degenerate triangles")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meshio.write(path, meshio.Mesh(points, [("triangle", triangles)]), file_format="stl", binary=False)
    return path


def triangle_areas(points: NDArray[np.float64], triangles: NDArray[np.int64]) -> NDArray[np.float64]:
    """Area of each triangle (m²)."""
    a, b, c = (points[triangles[:, k]] for k in range(3))
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def sawtooth_plate(
    length_x_m: float, length_y_m: float, z_m: float, teeth: int, amplitude_m: float, facing: int = 1
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A plate across the periodic cell with ``teeth`` sawtooth ridges along x (ridges along y).

    The tooth tips point ``facing`` (+1 up, −1 down) by ``amplitude_m`` from the base at ``z_m``.
    """
    if teeth < 1 or amplitude_m < 0.0 or facing not in (1, -1):
        raise ValueError(f"need teeth ≥ 1, amplitude ≥ 0 and facing ±1, got {teeth}, {amplitude_m}, {facing}")
    x = np.linspace(0.0, length_x_m, 2 * teeth + 1)
    z = z_m + facing * amplitude_m * (np.arange(x.size) % 2)
    points = np.concatenate(
        [np.column_stack([x, np.zeros_like(x), z]), np.column_stack([x, np.full_like(x, length_y_m), z])]
    )
    n = x.size
    k = np.arange(n - 1)
    triangles = np.concatenate(
        [np.column_stack([k, k + 1, k + n]), np.column_stack([k + 1, k + n + 1, k + n])]
    )
    return points, triangles


def floor_with_openings(
    length_x_m: float, length_y_m: float, z_m: float, openings: Sequence[tuple[float, float, float, float]]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A flat floor at ``z_m`` with rectangular openings ``(x0, x1, y0, y1)`` (drawpoints) left out.

    The floor is split on the grid of all opening edges; cells inside an opening are omitted.
    """
    xs = np.unique([0.0, length_x_m, *(v for o in openings for v in o[:2])])
    ys = np.unique([0.0, length_y_m, *(v for o in openings for v in o[2:])])
    for x0, x1, y0, y1 in openings:
        if not (0.0 <= x0 < x1 <= length_x_m and 0.0 <= y0 < y1 <= length_y_m):
            raise ValueError(f"opening {(x0, x1, y0, y1)} is not inside the floor")
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    points = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, z_m)])
    index = np.arange(gx.size).reshape(gx.shape)
    cx, cy = 0.5 * (xs[:-1, None] + xs[1:, None]), 0.5 * (ys[None, :-1] + ys[None, 1:])
    solid = np.ones((xs.size - 1, ys.size - 1), dtype=bool)
    for x0, x1, y0, y1 in openings:
        solid &= ~((cx > x0) & (cx < x1) & (cy > y0) & (cy < y1))
    i, j = np.nonzero(solid)
    a, b, c, d = index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]
    triangles = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return points, triangles
