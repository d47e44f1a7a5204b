"""How deep the linear contacts of the cave draw overlap (DESIGN §7): the check that K_n suits the
mine's stresses.

A linear spring carries a force F with an overlap δ = F / K_n, so a deep column loads soft elements
until they interpenetrate. Two limits follow, both measured, not assumed:

- an element pressed onto the floor mesh with δ → R has its centre at the triangles' plane and
  falls through (LIGGGHTS stops with "Lost atoms");
- two elements overlapping by a large part of a radius store ½ K_n δ², which a small shift of their
  neighbours releases as a jet (a pinch between two overlapping elements shot one of deep_strong's
  elements down at 70 m/s at 2e8 N/m, through the apex pillar).

The draw records the largest δ / R of any pair contact (R the smaller radius) and of any wall contact
(R the element's) over every energy frame, in ``draw.json`` → ``energy_budget``, and the rule warns
above :data:`OVERLAP_RATIO_WARNING`. The overlap at the column base is about σ_v (2R)² / K_n. The
largest ones are not that static load but impacts: elements falling into the void an extraction
leaves hit the gates and slopes at a few m/s, with δ ≈ v √(m / K_n), between the sampled frames
(deep_strong at 8e8 N/m: walls 0.59 over the energy frames, 0.055 over the sampled ones).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

OVERLAP_RATIO_WARNING = 0.75
"""Largest wall δ / R above which a draw is reported as having overlaps the contact law cannot carry
(the element's centre within a quarter radius of the mesh plane). Set from the runs there are
(2026-12-22): deep_strong at 2e8 N/m reached 0.81 and lost an element; at 8e8 N/m it reached 0.59
and lost none, and so did the default mine at 2e8 N/m (docs/cave.md §Contacts)."""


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

    def warning(self) -> str | None:
        """The text of the warning when the wall overlap passed :data:`OVERLAP_RATIO_WARNING`."""
        if self.wall <= OVERLAP_RATIO_WARNING:
            return None
        return (
            f"an element overlapped a floor or wall mesh by {self.wall:.2f} of its radius (step "
            f"{self.wall_step}; pairs up to {self.pair:.2f}): K_n is too soft for this column's "
            f"stress and an element may fall through the floor; raise cave.dem.kn_n_per_m (and "
            "cave.draw.event_steps with its square root, to keep the draw speed)"
        )
