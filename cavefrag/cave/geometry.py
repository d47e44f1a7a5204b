"""Sector geometry (docs/design.md §7): a grid of drawbells under a caved column, as triangle meshes (m).

Drawpoint (i, j) sits at the centre of its cell ``[i Sx, (i+1) Sx] × [j Sy, (j+1) Sy]``. Its drawbell is
an inverted frustum from the cell, less a flat apex-pillar strip of width ``m`` along its edges, at ``z
= D`` (the drawbell depth) down to the square opening of side ``a`` at ``z = 0``; neighbouring drawbells
meet in flat-topped apex pillars ``2 m`` wide on the cell edges. (A sharp ridge on a periodic boundary
is a poor support: it is seen from one side only.) The opening is closed by a gate at ``z = 0``:
elements are drawn by deleting those in the extraction zone above it (see :mod:`cavefrag.cave.setup`).
The lateral boundaries are periodic (an infinite regular layout) or vertical walls (an isolated sector).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Mesh = tuple[NDArray[np.float64], NDArray[np.int64]]


@dataclass(frozen=True)
class SectorGeometry:
    """Drawpoint grid and drawbell shape (m)."""

    drawpoints_x: int
    drawpoints_y: int
    spacing_x_m: float
    spacing_y_m: float
    opening_m: float
    drawbell_depth_m: float
    column_height_m: float

    def __post_init__(self) -> None:
        if self.opening_m >= min(self.spacing_x_m, self.spacing_y_m):
            raise ValueError(
                f"config key 'cave.sector.opening_m' = {self.opening_m!r}: must be smaller than both "
                f"drawpoint spacings ({self.spacing_x_m!r}, {self.spacing_y_m!r} m)"
            )

    @property
    def n_drawpoints(self) -> int:
        return self.drawpoints_x * self.drawpoints_y

    @property
    def length_x_m(self) -> float:
        return self.drawpoints_x * self.spacing_x_m

    @property
    def length_y_m(self) -> float:
        return self.drawpoints_y * self.spacing_y_m

    @property
    def footprint_m2(self) -> float:
        return self.length_x_m * self.length_y_m

    @property
    def top_m(self) -> float:
        """Height of the top of the caved column (the muck-pile surface held by entering rock)."""
        return self.drawbell_depth_m + self.column_height_m

    def drawpoint_centres_m(self) -> NDArray[np.float64]:
        """(n_drawpoints, 2) opening centres, x fastest (the order of ``cave.draw.rate_factors``)."""
        j, i = np.meshgrid(np.arange(self.drawpoints_y), np.arange(self.drawpoints_x), indexing="ij")
        return np.column_stack([(i.ravel() + 0.5) * self.spacing_x_m, (j.ravel() + 0.5) * self.spacing_y_m])

    def openings_m(self) -> NDArray[np.float64]:
        """(n_drawpoints, 4) opening rectangles (x0, x1, y0, y1)."""
        c = self.drawpoint_centres_m()
        h = 0.5 * self.opening_m
        return np.column_stack([c[:, 0] - h, c[:, 0] + h, c[:, 1] - h, c[:, 1] + h])

    def drawpoint_of(self, x_m: NDArray[np.float64], y_m: NDArray[np.float64]) -> NDArray[np.int64]:
        """Index of the drawpoint cell containing each (x, y) (positions wrapped into the sector)."""
        i = np.floor(np.mod(x_m, self.length_x_m) / self.spacing_x_m).astype(np.int64)
        j = np.floor(np.mod(y_m, self.length_y_m) / self.spacing_y_m).astype(np.int64)
        return np.clip(j, 0, self.drawpoints_y - 1) * self.drawpoints_x + np.clip(i, 0, self.drawpoints_x - 1)


def _quads_to_mesh(quads: list[NDArray[np.float64]]) -> Mesh:
    """Quads (4 corners, counter-clockwise seen from the side the normal points to) → triangles."""
    points = np.concatenate(quads)
    k = 4 * np.arange(len(quads))[:, None]
    triangles = np.concatenate([k + np.array([0, 1, 2]), k + np.array([0, 2, 3])])
    return points, triangles.astype(np.int64)


def drawbell_floor(geometry: SectorGeometry, pillar_margin_m: float) -> Mesh:
    """The floor of the sector: four sloping faces per drawbell and the flat apex-pillar strips of
    width ``pillar_margin_m`` along the cell edges (normals pointing up and in).

    The mesh is *conforming*: every flat piece ends where its neighbours end (each cell's border is
    four corner squares and four edge strips, the edge strips exactly as long as the slopes' top
    edges), so no vertex lies inside another triangle's edge. LIGGGHTS 3.8 keeps a sphere's contact
    with only one of two coplanar triangles that share a node; at a T-junction (a full-width strip
    meeting two shorter ones) it dropped the face that carried the sphere and kept an edge contact,
    and an element pressed onto the apex pillars sank through them and fell out of the box ("Lost
    atoms"; a sphere pushed along such a strip fell through at once, and stayed at its equilibrium
    height on the conforming layout — tests/cave/test_floor_mesh.py)."""
    quads = []
    d, h, m = geometry.drawbell_depth_m, 0.5 * geometry.opening_m, pillar_margin_m
    if not 0.0 < m < 0.5 * (min(geometry.spacing_x_m, geometry.spacing_y_m) - geometry.opening_m):
        raise ValueError(f"apex pillar margin {m!r} m leaves no drawbell slope")
    for cx, cy in geometry.drawpoint_centres_m():
        o0, o1 = cx - 0.5 * geometry.spacing_x_m, cx + 0.5 * geometry.spacing_x_m
        p0, p1 = cy - 0.5 * geometry.spacing_y_m, cy + 0.5 * geometry.spacing_y_m
        x0, x1, y0, y1 = o0 + m, o1 - m, p0 + m, p1 - m
        a0, a1, b0, b1 = cx - h, cx + h, cy - h, cy + h
        xs, ys = (o0, x0, x1, o1), (p0, y0, y1, p1)
        quads += [
            _flat(xs[i], xs[i + 1], ys[j], ys[j + 1], d)
            for i in range(3)
            for j in range(3)
            if (i, j) != (1, 1)
        ]
        quads += [
            np.array([[x0, y0, d], [a0, b0, 0.0], [a0, b1, 0.0], [x0, y1, d]]),  # west face
            np.array([[a1, b0, 0.0], [x1, y0, d], [x1, y1, d], [a1, b1, 0.0]]),  # east face
            np.array([[x0, y0, d], [x1, y0, d], [a1, b0, 0.0], [a0, b0, 0.0]]),  # south face
            np.array([[a0, b1, 0.0], [a1, b1, 0.0], [x1, y1, d], [x0, y1, d]]),  # north face
        ]
    return _quads_to_mesh(quads)


def _flat(x0: float, x1: float, y0: float, y1: float, z: float) -> NDArray[np.float64]:
    """A horizontal rectangle at height ``z`` (normal up)."""
    return np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])


def gates(geometry: SectorGeometry) -> Mesh:
    """The closed openings at ``z = 0`` (normals up)."""
    return _quads_to_mesh([_flat(x0, x1, y0, y1, 0.0) for x0, x1, y0, y1 in geometry.openings_m()])


def side_walls(geometry: SectorGeometry, top_m: float) -> Mesh:
    """Four vertical walls around the sector from ``z = 0`` to ``top_m`` (normals pointing inward)."""
    lx, ly = geometry.length_x_m, geometry.length_y_m
    quads = [
        np.array([[0.0, 0.0, 0.0], [0.0, ly, 0.0], [0.0, ly, top_m], [0.0, 0.0, top_m]]),
        np.array([[lx, ly, 0.0], [lx, 0.0, 0.0], [lx, 0.0, top_m], [lx, ly, top_m]]),
        np.array([[lx, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, top_m], [lx, 0.0, top_m]]),
        np.array([[0.0, ly, 0.0], [lx, ly, 0.0], [lx, ly, top_m], [0.0, ly, top_m]]),
    ]
    return _quads_to_mesh(quads)


def normals(mesh: Mesh) -> NDArray[np.float64]:
    """Unit normals of the triangles (right-hand rule)."""
    points, triangles = mesh
    a, b, c = (points[triangles[:, k]] for k in range(3))
    n = np.cross(b - a, c - a)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def horizontal_projected_area_m2(mesh: Mesh) -> float:
    """Area of the mesh projected on the horizontal plane (the floor carries the column's weight on it)."""
    points, triangles = mesh
    a, b, c = (points[triangles[:, k]] for k in range(3))
    return float(0.5 * np.abs(np.cross(b - a, c - a)[:, 2]).sum())
