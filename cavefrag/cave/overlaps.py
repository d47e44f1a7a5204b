"""How deep the linear contacts of the cave draw overlap (docs/design.md §7): the record of whether K_n suits
the mine's stresses.

A linear spring carries a force F with an overlap δ = F / K_n, so a deep column loads soft elements
until they interpenetrate. Two failures follow:

- an element pressed onto the floor mesh with δ → R has its centre at the triangles' plane and
  falls through (LIGGGHTS stops with "Lost atoms");
- two elements overlapping by a large part of a radius store ½ K_n δ², which a small shift of their
  neighbours releases as a jet (a pinch between two overlapping elements shot one of deep_strong's
  elements down at 70 m/s at 2e8 N/m, through the apex pillar).

The draw records the largest δ / R of any pair contact (R the smaller radius) and of any wall contact
(R the element's) over every energy frame, in ``draw.json`` → ``energy_budget``. The overlap at the
column base is about σ_v (2R)² / K_n. The largest ones are not that static load but impacts:
elements falling into the void an extraction leaves hit the gates and slopes at a few m/s, with
δ ≈ v √(m / K_n), between the sampled frames. They are a record, not a pass mark (2026-12-22): the
default mine at 2e8 N/m reached 0.86 (pairs) and 0.86 (walls) and lost nothing, deep_strong at 2e8
N/m reached at least 0.74 / 0.81 and lost an element to a pinch, and at 8e8 N/m 0.47 / 0.59 and lost
nothing (docs/cave.md §Contacts). A δ / R of 1 would put a centre on a mesh plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


def pair_overlap_ratio(delta_m: NDArray, radius_i_m: NDArray, radius_j_m: NDArray) -> float:
    """Largest δ / min(R_i, R_j) over the pair contacts (0 without contacts)."""
    if np.size(delta_m) == 0:
        return 0.0
    return float(np.max(np.maximum(delta_m, 0.0) / np.minimum(radius_i_m, radius_j_m)))


def wall_overlap_ratio(delta_m: NDArray, radius_m: NDArray) -> float:
    """Largest δ / R over the wall contacts (0 without contacts)."""
    if np.size(delta_m) == 0:
        return 0.0
    return float(np.max(np.maximum(delta_m, 0.0) / radius_m))


@dataclass
class OverlapMaximum:
    """Running maxima of δ / R over the frames of one draw."""

    pair: float = 0.0
    wall: float = 0.0
    wall_step: int = -1

    def add(self, step: int, pair_ratio: float, wall_ratio: float) -> None:
        self.pair = max(self.pair, pair_ratio)
        if wall_ratio > self.wall:
            self.wall, self.wall_step = wall_ratio, step

    def summary(self) -> dict[str, float | int]:
        """The maxima as ``draw.json`` → ``energy_budget`` keys (dimensionless, and the frame's step)."""
        return {
            "max_pair_overlap_ratio": self.pair,
            "max_wall_overlap_ratio": self.wall,
            "max_wall_overlap_step": self.wall_step,
        }
