"""What the hybrid cave stages read of a mine config: the params of each workflow rule that predicts
from the cave (so editing a key a rule does not read re-runs nothing), and the config sections a
rule's script rebuilds from them."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

MINE_KEYS = ("name", "rock_density_kg_m3", "bulk_porosity", "report_months")
"""The ``mine`` keys the hybrid stages read (densities, the reporting windows, the name in notes)."""
DEM_CAVE_KEYS = ("shear_efficiency_xi", "air_gap_m", "air_gap_table", "energy_bins")
"""The ``cave`` keys of a prediction from the DEM element histories."""
NOMINAL_CAVE_KEYS = ("shear_efficiency_xi", "air_gap_m", "nominal")
"""The ``cave`` keys of the nominal quick look (``cave.loading: nominal``, one path for all ore)."""


def hybrid_params(config: Mapping[str, Any], *, dem: bool) -> dict[str, Any]:
    """The ``mine``, ``ore`` and ``cave`` params of a rule predicting the cave stages: from the DEM
    element histories (``dem``), or along the nominal path."""
    cave_keys = DEM_CAVE_KEYS if dem else NOMINAL_CAVE_KEYS
    return {
        "mine": {k: config["mine"][k] for k in MINE_KEYS},
        "ore": config["ore"],
        "cave": {k: config["cave"][k] for k in cave_keys},
    }


def hybrid_config(mine: Mapping[str, Any], ore: Mapping[str, Any], cave: Mapping[str, Any]) -> dict[str, Any]:
    """The config sections a hybrid-stage script reads, from its rule's :func:`hybrid_params`."""
    return {"mine": mine, "ore": ore, "cave": cave}
