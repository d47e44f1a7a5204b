"""Load, validate and hash a mine config (each section's owner builds its own objects from it).

The JSON Schema in ``workflow/schemas/config.schema.yaml`` is the one description of the config
(types, units, ranges, defaults). Validation here is the same as in ``workflow/rules/common.smk``
(``snakemake.utils.validate`` with defaults filled in) plus the checks a schema cannot express
(K1 < K2, monotone t-family, a table PSD summing to 1, …). Every error names the key and value.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import jsonschema
import yaml

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_flowsheet
from cavefrag.comminution.compression import HardinParameters

REPO_ROOT = Path(__file__).resolve().parent.parent
SCHEMA_PATH = REPO_ROOT / "workflow" / "schemas" / "config.schema.yaml"


T = TypeVar("T")


class ConfigError(ValueError):
    """A config value is missing, unknown, of the wrong type or out of range."""


def load_config(path: str | Path) -> dict[str, Any]:
    """Read a YAML config file, validate it, fill defaults and return it."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read config {path}: {exc}") from exc
    if not isinstance(raw, dict):
        raise ConfigError(f"config {path} must be a mapping of sections, got {type(raw).__name__}")
    return validate_config(raw)


def load_schema() -> dict[str, Any]:
    """The config JSON Schema as a dict."""
    return yaml.safe_load(SCHEMA_PATH.read_text())


def validate_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """Validate ``config`` against the schema and the semantic rules; return a copy with defaults."""
    cfg = copy.deepcopy(dict(config))
    schema = load_schema()
    validator_cls = jsonschema.validators.validator_for(schema)
    error = jsonschema.exceptions.best_match(validator_cls(schema).iter_errors(cfg))
    if error is not None:
        raise ConfigError(_describe(error))
    # fill defaults exactly as the Snakemake workflow does
    from snakemake.utils import validate

    validate(cfg, str(SCHEMA_PATH), set_default=True)
    check_semantics(cfg)
    return cfg


def _describe(error: jsonschema.exceptions.ValidationError) -> str:
    key = _dotted(error.absolute_path) or "<top level>"
    value = error.instance
    shown = "" if isinstance(value, dict | list) else f" = {value!r}"
    return f"config key '{key}'{shown}: {error.message}"


def _dotted(path: Any) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def check_semantics(cfg: Mapping[str, Any]) -> None:
    """Checks the schema cannot express; raise :class:`ConfigError` naming key and value.

    Each section's owner builds its own objects (``from_config``); a failure is reported under the
    section that holds the offending value.
    """
    primary = cfg["primary_psd"]
    if primary["model"] == "swebrec" and primary["x50_m"] >= primary["xmax_m"]:
        raise ConfigError(
            f"config key 'primary_psd.x50_m' = {primary['x50_m']!r}: must be smaller than "
            f"primary_psd.xmax_m = {primary['xmax_m']!r}"
        )
    grid = _built("size_classes", psd.grid_from_config, cfg["size_classes"])
    for key in ("x50_m", "xmax_m"):
        if key in primary and primary[key] >= grid.upper_m[0]:
            raise ConfigError(
                f"config key 'primary_psd.{key}' = {primary[key]!r}: must be below size_classes.top_m "
                f"= {grid.upper_m[0]!r}"
            )
    _built("primary_psd", psd.primary_from_config, primary, grid)
    _built("ore.hardin", HardinParameters.from_config, cfg["ore"]["hardin"])
    ore = _built("ore.t_family", OreBreakage.from_config, cfg["ore"])
    _built("circuit.devices", build_flowsheet, cfg["circuit"]["devices"], ore)


def _built(key: str, build: Callable[..., T], *args: Any) -> T:
    """``build(*args)``, with a ``ValueError`` reported as a :class:`ConfigError` under ``key``."""
    try:
        return build(*args)
    except ValueError as exc:
        raise ConfigError(f"config key '{key}': {exc}") from exc


def config_hash(values: Mapping[str, Any]) -> str:
    """Short SHA-256 (12 hex digits) of a JSON-serialisable mapping of config values, key order ignored.

    DEM results are keyed by the hash of exactly the values their rules receive as params (e.g.
    :func:`cavefrag.shear_cell.setup.dem_params`), so an edit outside them never re-runs LIGGGHTS.
    """
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:12]
