"""Element positions of the cave fill and of its top-up layers, made in Python from a seeded generator.

LIGGGHTS's ``insert/pack`` fills each MPI subdomain on its own, so the count, radii and positions of
a fill depend on the rank count (the default sector held 8316 elements on 1 rank and 8116 on 2, the
CI sector 594 and 444 of 792) and on how many random trials succeed ("Less insertions than
requested"). Here the positions are made once, independent of the decomposition, and the deck reads
them with ``read_data FILE add``, which gives each element to the rank that owns its position and
keeps the file's IDs (docs/design.md §7, Reproducibility):

* :func:`random_packing`: random sequential addition in a :class:`Slab` (periodic along x and y, or
  a largest radius off the walls) to solid fraction :data:`RANDOM_FILL_FRACTION`, half the elements
  small and half large, from ``numpy.random.default_rng((seed, stream, index))`` (``insert/pack``
  with ``particledistribution/discrete`` 0.5/0.5 had put 42 % small ones in the default sector);
* no two spheres overlap (:func:`minimum_gap_m`, checked before a file is written), so nothing is
  thrown out of the box by an overlap when it is read in;
* the caller (:mod:`cavefrag.cave.deck`) fixes the IDs: the fill has 1…N and every top-up layer
  its own block after it, so an ID is never reused and is the same at any rank count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

RANDOM_FILL_FRACTION = 0.33
"""Solid fraction of the random loose fill and of a top-up layer, counting each element's whole
volume in its slab: random sequential addition of these bidisperse spheres jams near 0.38, so 0.33
is reached with a few candidates per element; the fill settles to a random packing of ~0.6."""
LAYER_THICKNESS_RADII = 6.0
"""Height of a top-up layer in largest radii, its radii included (a band of 4 R_large for centres)."""
LAYER_FILL_FRACTION = 0.28
"""Solid fraction of a top-up layer: a thin slab packs looser (wall effect) than the fill."""
CANDIDATES_PER_BATCH = 4096
NEAREST_KEPT = 48
"""Kept centres looked at per candidate: more than fit within two largest radii of a point."""
MAX_CANDIDATES_PER_ELEMENT = 200
FILL_STREAM, SETTLE_STREAM, DRAW_STREAM = 0, 1, 2
"""Random streams: the fill, the top-up layers of the settle, those of the draw."""


def mean_element_volume_m3(radius_small_m: float, radius_large_m: float) -> float:
    """Mean volume of elements of two radii, half of them each."""
    return 0.5 * sum(4.0 / 3.0 * math.pi * r**3 for r in (radius_small_m, radius_large_m))


@dataclass(frozen=True)
class Slab:
    """Where centres may go: the sector's footprint (periodic along x and y, or walls a largest radius
    away) between heights ``z0_m`` and ``z1_m``, for spheres of two radii."""

    length_x_m: float
    length_y_m: float
    periodic: bool
    radius_small_m: float
    radius_large_m: float
    z0_m: float
    z1_m: float

    @property
    def margin_m(self) -> float:
        return 0.0 if self.periodic else self.radius_large_m

    @property
    def mean_volume_m3(self) -> float:
        return mean_element_volume_m3(self.radius_small_m, self.radius_large_m)

    def capacity(self, fraction: float = RANDOM_FILL_FRACTION) -> int:
        """Elements at solid ``fraction`` of the slab (its centre band plus a radius each side)."""
        area = (self.length_x_m - 2.0 * self.margin_m) * (self.length_y_m - 2.0 * self.margin_m)
        return int(
            fraction * area * (self.z1_m - self.z0_m + 2.0 * self.radius_large_m) / self.mean_volume_m3
        )

    def height_for(self, count: int, fraction: float = RANDOM_FILL_FRACTION) -> float:
        """Centre-band height that holds ``count`` elements at solid ``fraction``."""
        area = (self.length_x_m - 2.0 * self.margin_m) * (self.length_y_m - 2.0 * self.margin_m)
        return max(count * self.mean_volume_m3 / (fraction * area) - 2.0 * self.radius_large_m, 0.0)

    def box(self) -> NDArray[np.float64] | None:
        """cKDTree box of the periodic images (z far wider than the slab: not periodic in effect)."""
        if not self.periodic:
            return None
        return np.array([self.length_x_m, self.length_y_m, self.z1_m - self.z0_m + 8.0 * self.radius_large_m])


@dataclass(frozen=True)
class Packing:
    """Elements to insert: IDs, radii (m), densities (kg/m³) and centres (m)."""

    ids: NDArray[np.int64]
    radii_m: NDArray[np.float64]
    density_kg_m3: float
    positions_m: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.ids)


def _tree_coordinates(positions: NDArray[np.float64], slab: Slab) -> NDArray[np.float64]:
    shifted = positions - np.array([0.0, 0.0, slab.z0_m - 4.0 * slab.radius_large_m])
    if slab.periodic:
        shifted[:, :2] %= (slab.length_x_m, slab.length_y_m)
    return shifted


def random_packing(
    slab: Slab, count: int, first_id: int, density: float, seed: int, stream: int, index: int
) -> Packing:
    """``count`` non-overlapping spheres in ``slab``, half of them small and half large (the odd one
    large): the large ones first, then the small ones, each by random sequential addition (uniform
    candidate centres from ``numpy.random.default_rng((seed, stream, index))``, taken in order, kept
    if they overlap no kept sphere, periodic images included; batches of at most
    :data:`CANDIDATES_PER_BATCH` are taken as if one candidate at a time). IDs run from
    ``first_id`` upward in height. ValueError if the slab cannot take ``count`` spheres."""
    rng = np.random.default_rng((seed, stream, index))
    n_small = count // 2
    xyz, radii = np.empty((0, 3)), np.empty(0)
    for radius, n in ((slab.radius_large_m, count - n_small), (slab.radius_small_m, n_small)):
        xyz, radii = _add_spheres(slab, xyz, radii, radius, n, rng)
    order = np.argsort(xyz[:, 2], kind="stable")
    return Packing(np.arange(first_id, first_id + count, dtype=np.int64), radii[order], density, xyz[order])


def _add_spheres(
    slab: Slab,
    kept_xyz: NDArray[np.float64],
    kept_r: NDArray[np.float64],
    radius: float,
    n: int,
    rng: np.random.Generator,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    lo = np.array([slab.margin_m, slab.margin_m, slab.z0_m])
    hi = np.array([slab.length_x_m - slab.margin_m, slab.length_y_m - slab.margin_m, slab.z1_m])
    box, reach = slab.box(), slab.radius_large_m + radius
    target, tried, batch = len(kept_r) + n, 0, min(CANDIDATES_PER_BATCH, max(8 * n, 64))
    while len(kept_r) < target:
        if tried > MAX_CANDIDATES_PER_ELEMENT * n:
            size = "large" if radius == slab.radius_large_m else "small"
            raise ValueError(
                f"random fill: only {len(kept_r) - target + n} of {n} {size} elements (R = {radius:.3g} m) "
                f"fit among {target - n} others between z = {slab.z0_m:.4g} and {slab.z1_m:.4g} m over "
                f"{slab.length_x_m:.4g} m × {slab.length_y_m:.4g} m after {tried} candidates"
            )
        xyz = lo + rng.random((batch, 3)) * (hi - lo)
        tried += batch
        ok = np.ones(batch, bool)
        points = _tree_coordinates(xyz, slab)
        if len(kept_r):  # against the kept spheres: at most NEAREST_KEPT centres are within reach
            tree = cKDTree(_tree_coordinates(kept_xyz, slab), boxsize=box)
            distance, near = tree.query(points, k=NEAREST_KEPT, distance_upper_bound=reach)
            found = near < len(kept_r)
            contact = radius + np.where(found, kept_r[np.minimum(near, len(kept_r) - 1)], 0.0)
            ok &= ~np.any(found & (distance < contact), axis=1)
        pairs = cKDTree(points, boxsize=box).query_pairs(2.0 * radius, output_type="ndarray")
        for i, j in pairs[np.lexsort((pairs[:, 0], pairs[:, 1]))] if len(pairs) else ():
            if ok[i]:  # within the batch, in candidate order (pairs sorted by the later one)
                ok[j] = False
        take = np.flatnonzero(ok)[: target - len(kept_r)]
        kept_xyz = np.vstack([kept_xyz, xyz[take]])
        kept_r = np.concatenate([kept_r, np.full(len(take), radius)])
    return kept_xyz, kept_r


def _distances(
    a: NDArray[np.float64], b: NDArray[np.float64], box: NDArray[np.float64] | None
) -> NDArray[np.float64]:
    delta = a - b
    if box is not None:
        delta -= box * np.round(delta / box)
    return np.linalg.norm(delta, axis=-1)


def minimum_gap_m(packing: Packing, slab: Slab) -> float:
    """Smallest surface gap between two elements (m, negative = overlap), periodic images included
    when the slab is periodic; ``inf`` when no two centres are within two largest radii."""
    points, box = _tree_coordinates(packing.positions_m, slab), slab.box()
    pairs = cKDTree(points, boxsize=box).query_pairs(2.0 * slab.radius_large_m, output_type="ndarray")
    if not len(pairs):
        return math.inf
    radii = packing.radii_m
    return float(
        (
            _distances(points[pairs[:, 0]], points[pairs[:, 1]], box)
            - radii[pairs[:, 0]]
            - radii[pairs[:, 1]]
        ).min()
    )


def write_data_file(path: str | Path, packing: Packing, slab: Slab) -> Path:
    """A LIGGGHTS data file for ``read_data FILE add`` (atom style granular: ID, type, diameter,
    density, x, y, z), checked overlap-free; written to a temp name and renamed."""
    gap = minimum_gap_m(packing, slab)
    if not gap > 0.0:
        raise ValueError(f"the generated packing overlaps (smallest gap {gap:.3g} m)")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = "\n".join(
        f"{i} 1 {2.0 * r!r} {packing.density_kg_m3!r} {x!r} {y!r} {z!r}"
        for i, r, (x, y, z) in zip(
            packing.ids.tolist(), packing.radii_m.tolist(), packing.positions_m.tolist(), strict=True
        )
    )
    text = f"cavefrag elements\n\n{len(packing)} atoms\n1 atom types\n\nAtoms\n\n{rows}\n"
    temp = path.with_name(f".{path.name}.tmp")
    temp.write_text(text)
    temp.replace(path)
    return path
