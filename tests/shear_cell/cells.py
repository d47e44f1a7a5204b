"""The shear cells of the tests, built from the schema defaults of the two DEM sections only.

The default cell is ``config/config.yaml`` (which leaves ``shear_cell`` to the schema defaults); the
CI cell adds the ``shear_cell`` keys of the ``config/ci.yaml`` overlay. Only the ``shear_cell`` and
``numerics`` sections are read and validated, so these tests do not depend on the rest of a mine.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import jsonschema
import yaml

from cavefrag.core.schema import load_schema
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params

REPO = Path(__file__).resolve().parents[2]


def _section(name: str, given: dict[str, Any]) -> dict[str, Any]:
    schema = load_schema()["properties"][name]
    values = {k: p["default"] for k, p in schema["properties"].items() if "default" in p} | given
    jsonschema.validate(values, schema)
    return values


def _file_section(path: Path, name: str) -> dict[str, Any]:
    return dict((yaml.safe_load(path.read_text()) or {}).get(name) or {})


def cell_config(ci: bool = True, numerics: dict[str, Any] | None = None, **shear: Any) -> dict[str, Any]:
    """``{"shear_cell": …, "numerics": …}`` of the CI (or default) cell with ``shear`` overrides."""
    files = [REPO / "config" / "config.yaml"] + ([REPO / "config" / "ci.yaml"] if ci else [])
    shear_values: dict[str, Any] = {}
    numeric_values: dict[str, Any] = {}
    for path in files:
        shear_values |= _file_section(path, "shear_cell")
        numeric_values |= _file_section(path, "numerics")
    return {
        "shear_cell": _section("shear_cell", shear_values | shear),
        "numerics": _section("numerics", numeric_values | (numerics or {})),
    }


def cell(ci: bool = True, numerics: dict[str, Any] | None = None, **shear: Any) -> ShearCellSetup:
    """The CI (or default) shear cell, validated, with ``shear`` and ``numerics`` overrides."""
    return ShearCellSetup.from_config(dem_params(cell_config(ci, numerics, **shear)))
