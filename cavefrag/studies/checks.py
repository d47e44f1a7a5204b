"""The studies' config checks a schema cannot express (called from
:func:`cavefrag.config.semantics.check_semantics`): every speed-against-accuracy setting can be built,
and the ``uncertainty`` section resolves to inputs whose very samples hold.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cavefrag.cave.checks import check_cave_sector
from cavefrag.comminution.checks import check_size_class_count
from cavefrag.core.errors import key_value
from cavefrag.core.schema import load_schema
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params
from cavefrag.studies.settings import STUDIES, study_settings
from cavefrag.studies.uncertainty.input_keys import XI_KEY
from cavefrag.studies.uncertainty.inputs import active_inputs, resolve_inputs
from cavefrag.studies.uncertainty.sampling import check_samples, correlation_matrix, sample_inputs


def check_study_settings(cfg: Mapping[str, Any]) -> None:
    """Every setting of every study can be built, before anything runs: the cave study's sector keys
    against the ``cave.sector`` schema, then each setting's own checks (timestep against the critical
    times, drawbell geometry, the cave's memory estimate, size-class count). Raises ValueError
    naming the setting."""
    import jsonschema

    sector_schema = load_schema()["properties"]["cave"]["properties"]["sector"]
    sector_schema = {k: v for k, v in sector_schema.items() if k != "default"}
    try:
        jsonschema.validate(dict(cfg["speed_accuracy"]["cave"]["sector"]), sector_schema)
    except jsonschema.ValidationError as exc:
        raise ValueError(f"config key 'speed_accuracy.cave.sector': {exc.message}") from None
    build = {
        "shear_cell": lambda c: ShearCellSetup.from_config(dem_params(c)),
        "cave": check_cave_sector,  # the sector's own checks, its memory estimate included
        "comminution": lambda c: check_size_class_count(c["size_classes"]),
    }
    for study in STUDIES:
        for setting in study_settings(cfg, study):
            try:
                build[study](setting.config)
            except ValueError as exc:
                raise ValueError(
                    f"config key 'speed_accuracy.{study}.{setting.knob}' = {setting.value:g}: {exc}"
                ) from None


def check_uncertainty(config: Mapping[str, Any]) -> None:
    """Validation of the ``uncertainty`` section (called from :func:`cavefrag.config.check_semantics`)."""

    section = config["uncertainty"]
    base = section["samples"]
    if base & (base - 1):
        raise ValueError(f"{key_value('uncertainty.samples', base)}: must be a power of 2 (Sobol balance)")
    inputs = resolve_inputs(config, load_schema(), xi_nominal=0.5)
    if inputs:  # the very samples the study will run (ξ's own value does not enter these checks)
        check_samples(
            config, sample_inputs(inputs, correlation_matrix(config, inputs), base, section["seed"])
        )
    spec = active_inputs(config).get(XI_KEY, {})
    if spec.get("distribution") == "from_backanalysis":
        measured = config["measured"]
        if config["cave"]["loading"] != "dem" or not (measured["drawpoint"] or measured.get("synthetic")):
            raise ValueError(
                f"{key_value(f'uncertainty.inputs.{XI_KEY}.distribution', 'from_backanalysis')}: needs the "
                "DEM cave (cave.loading: dem) and measured drawpoint sieving (measured.drawpoint or "
                "measured.synthetic)"
            )


__all__ = [
    "check_study_settings",
    "check_uncertainty",
]
