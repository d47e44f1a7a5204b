"""Wall time a cave DEM run needs, estimated from the config before anything runs (the validator prints it).

LIGGGHTS's cost is nearly proportional to atom-steps (elements × timesteps). The estimate counts

* the settle: :meth:`CaveSetup.expected_elements` × :attr:`CaveSetup.settle_steps`;
* the draw: the same elements × events × ``event_steps``, the events being the mass drawn (warm-up
  included) over the mass of one event at every drawpoint (its extraction zone, the opening's square up
  to ``extraction_height_m``, at the bulk density) times :data:`EVENTS_PER_ESTIMATE`;

at :data:`ATOM_STEPS_PER_RANK_S` per rank and :data:`PARALLEL_EFFICIENCY`. It is an order of magnitude for
planning a cluster job (its ``runtime``), not a promise: a draw that hangs up or arches runs longer.
"""

from __future__ import annotations

from dataclasses import dataclass

from cavefrag.cave.setup import CaveSetup

ATOM_STEPS_PER_RANK_S = 1.0e6
"""Atom-steps per second on one rank, a cautious figure: with this deck the default draw on 1 rank ran
1.0e6 (energy frames every 100 steps), the CI draw 1.1e6 and the isolated-draw calibration (energy frames
only at the events, 4 500 elements) 1.7e6 (2026-12-22, this project's 2-core machine); an older deck
without energy frames reached 4.6e6 in the draw of 8 300 elements (docs/results.md §7, MPI ranks)."""
PARALLEL_EFFICIENCY = 0.6
"""Speed-up per rank beyond the first: 2 ranks drew the default one-cell sector (2 155 elements) only
1.24× faster (docs/cluster.md), 62 %; larger sectors decompose better, so this is a cautious figure."""
EVENTS_PER_ESTIMATE = 1.3
"""Events counted over events estimated from the extraction zone's bulk mass: 1.2 (CI draw, 78 events)
and 1.4 (default draw, 398 events): an event takes only the elements whose centres are in the zone."""


@dataclass(frozen=True)
class DemCost:
    """Estimated atom-steps and wall time (s) of a settle and a draw on ``ranks`` ranks."""

    elements: int
    settle_steps: int
    draw_steps: int
    ranks: int

    @property
    def speed_atom_steps_per_s(self) -> float:
        return ATOM_STEPS_PER_RANK_S * (1.0 + PARALLEL_EFFICIENCY * (self.ranks - 1))

    @property
    def settle_s(self) -> float:
        return self.elements * self.settle_steps / self.speed_atom_steps_per_s

    @property
    def draw_s(self) -> float:
        return self.elements * self.draw_steps / self.speed_atom_steps_per_s

    def describe(self) -> str:
        hours = (self.settle_s + self.draw_s) / 3600.0
        return (
            f"≈ {hours:.2g} h of LIGGGHTS on {self.ranks} rank(s) (settle {self.settle_s / 3600.0:.2g} h, "
            f"draw {self.draw_s / 3600.0:.2g} h; {self.elements:.3g} elements, "
            f"{self.settle_steps + self.draw_steps:.3g} steps)"
        )


def estimate_dem_cost(setup: CaveSetup, ranks: int) -> DemCost:
    """The atom-steps of ``setup``'s settle and draw (module doc) on ``ranks`` ranks."""
    if ranks < 1:
        raise ValueError(f"ranks must be ≥ 1, got {ranks!r}")
    event_kg = setup.geometry.n_drawpoints * setup.extraction_zone_kg
    events = EVENTS_PER_ESTIMATE * setup.drawn_kg / event_kg
    return DemCost(setup.expected_elements(), setup.settle_steps, int(events * setup.event_steps), ranks)
