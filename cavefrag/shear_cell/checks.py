"""Config check of the shear cell a schema cannot express: it can be built (timestep against the
critical times). Raises ``ValueError`` naming the key and the value."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cavefrag.core.errors import key_value
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params


def check_shear_cell(config: Mapping[str, Any]) -> None:
    """The shear cell can be built (its timestep against the critical times), at validation rather
    than when its rule starts."""
    try:
        ShearCellSetup.from_config(dem_params(config))
    except ValueError as exc:
        shear = config["shear_cell"]
        key = "shear_cell.timestep_s" if shear.get("timestep_s") else "numerics.timestep_fraction"
        value = shear["timestep_s"] or config["numerics"]["timestep_fraction"]
        raise ValueError(f"{key_value(key, value)}: {exc}") from None
