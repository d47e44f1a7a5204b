"""The checks a schema cannot express, each domain's own in a fixed order (the first failure is reported).

Each domain checks its own sections (``cavefrag/<domain>/checks.py``) and builds its own objects from
the config (``from_config``); this module only calls them in order and reports a ``ValueError`` as a
:class:`~cavefrag.core.errors.ConfigError` under the key that holds the offending value.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, TypeVar

from cavefrag.cave import checks as cave_checks
from cavefrag.comminution import checks as comminution_checks
from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_flowsheet
from cavefrag.comminution.compression import HardinParameters
from cavefrag.config.input_files import check_input_files
from cavefrag.core.errors import ConfigError, key_value
from cavefrag.hybrid import checks as hybrid_checks
from cavefrag.shear_cell import checks as shear_cell_checks
from cavefrag.studies.checks import check_study_settings, check_uncertainty

T = TypeVar("T")

SHARED_RESULTS = ("shear_cell", "cave")
"""Folders of ``results/`` that belong to no mine (the DEM runs shared by hash): not a mine name."""


def check_mine_name(mine: Mapping[str, Any]) -> None:
    """``results/<mine.name>/`` must not be a folder the workflow shares between mines."""
    if mine["name"] in SHARED_RESULTS:
        raise ValueError(
            f"{key_value('mine.name', mine['name'])}: results/{mine['name']}/ holds the DEM runs of "
            f"every mine (reserved: {', '.join(SHARED_RESULTS)})"
        )


def check_semantics(cfg: Mapping[str, Any]) -> None:
    """Checks the schema cannot express; raise :class:`ConfigError` naming key and value.

    Each section's owner builds its own objects (``from_config``); a failure is reported under the
    key that holds the offending value. The size-class count is checked before any grid exists.
    """
    _built("mine.name", check_mine_name, cfg["mine"])
    _built("size_classes", comminution_checks.check_size_class_count, cfg["size_classes"])
    primary = cfg["primary_psd"]
    if primary["model"] == "swebrec" and primary["x50_m"] >= primary["xmax_m"]:
        raise ConfigError(
            f"config key 'primary_psd.x50_m' = {primary['x50_m']!r}: must be smaller than "
            f"primary_psd.xmax_m = {primary['xmax_m']!r}"
        )
    grid = _built("size_classes", psd.grid_from_config, cfg["size_classes"])
    _built("primary_psd", comminution_checks.check_primary_below_top, primary, float(grid.upper_m[0]))
    _built("cave.oversize_m", cave_checks.check_oversize_below_top, cfg["cave"], float(grid.upper_m[0]))
    _built("primary_psd", psd.primary_from_config, primary, grid)
    _built("ore.hardin", HardinParameters.from_config, cfg["ore"]["hardin"])
    ore = _built("ore.t_family", OreBreakage.from_config, cfg["ore"])
    _built("cave.nominal.void_ratio", cave_checks.check_void_ratio, cfg)
    _built("mine.report_months", hybrid_checks.check_report_months, cfg["mine"])
    _built("cave.air_gap_table", cave_checks.check_air_gap_table, cfg["cave"])
    _built("cave.sector", cave_checks.check_cave_sector, cfg)
    _built("shear_cell", shear_cell_checks.check_shear_cell, cfg)
    _built("measured.drawpoint", hybrid_checks.check_measured_windows, cfg)
    _built("measured.xi_bounds", hybrid_checks.check_xi_bounds, cfg["measured"])
    _built("circuit.devices", comminution_checks.check_device_names, cfg["circuit"]["devices"])
    _built("circuit.devices", build_flowsheet, cfg["circuit"]["devices"], ore)
    _built("attrition", check_input_files, cfg)
    _built("speed_accuracy", check_study_settings, cfg)
    _built("uncertainty", check_uncertainty, cfg)
    _built("measured.fit_with", hybrid_checks.check_fit_with, cfg)


def _built(key: str, build: Callable[..., T], *args: Any) -> T:
    """``build(*args)``, with a ``ValueError`` reported as a :class:`ConfigError` under ``key``.

    A message of a domain's ``checks`` module already names its key and is passed on as it is.
    """
    try:
        return build(*args)
    except ValueError as exc:
        message = str(exc)
        raise ConfigError(
            message if message.startswith("config key '") else f"config key '{key}': {exc}"
        ) from exc
