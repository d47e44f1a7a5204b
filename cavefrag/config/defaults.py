"""The defaults a config gets after it has passed the schema: the schema's own, then derived values."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import jsonschema

from cavefrag.cave.schedule_csv import read_schedule_csv, schedule_boundaries
from cavefrag.comminution.compression import void_ratio_from_porosity


def fill_schema_defaults(config: dict[str, Any], schema: Mapping[str, Any]) -> None:
    """Fill every missing key that has a ``default`` in the schema, in place, while validating.

    The rule of Snakemake's ``snakemake.utils.validate(..., set_default=True)`` (the recipe in the
    jsonschema FAQ on a Draft 2020-12 validator): before a ``properties`` keyword is checked, each
    property with a default that the instance lacks is set to that default (the schema's own object,
    not a copy, as there), so sections are filled top-down in the schema's order.
    """
    base = jsonschema.Draft202012Validator
    check_properties = base.VALIDATORS["properties"]

    def set_defaults(
        validator: Any, properties: Mapping[str, Any], instance: Any, subschema: Mapping[str, Any]
    ) -> Iterator[jsonschema.ValidationError]:
        for name, property_schema in properties.items():
            if "default" in property_schema:
                instance.setdefault(name, property_schema["default"])
        yield from check_properties(validator, properties, instance, subschema)

    jsonschema.validators.extend(base, {"properties": set_defaults})(dict(schema)).validate(config)


def derive_void_ratio(config: dict[str, Any]) -> None:
    """Fill ``cave.nominal.void_ratio`` from ``mine.bulk_porosity`` when it is absent (in place)."""
    nominal = config["cave"]["nominal"]
    if "void_ratio" not in nominal:
        nominal["void_ratio"] = void_ratio_from_porosity(config["mine"]["bulk_porosity"])


def derive_report_months(config: dict[str, Any]) -> None:
    """``mine.report_months`` from the periods of ``cave.draw.schedule_csv`` when a schedule is named
    and the months are not (in place; before the schema defaults fill in [6, 12])."""
    path = config.get("cave", {}).get("draw", {}).get("schedule_csv")
    if path and "report_months" not in config.get("mine", {}):
        config.setdefault("mine", {})["report_months"] = schedule_boundaries(read_schedule_csv(path))
