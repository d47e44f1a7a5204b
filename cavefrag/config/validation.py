"""Validate a merged config: shape, schema, defaults, semantics — one error line naming key and value.

1. the shape (:mod:`cavefrag.config.structure`: nesting depth) before the schema recurses;
2. the schema (``workflow/schemas/config.schema.yaml``), with NaN/±inf refused everywhere (JSON
   Schema bounds compare false with NaN);
3. ``mine.report_months`` from a schedule's periods when not given, the schema defaults
   (:func:`cavefrag.config.defaults.fill_schema_defaults`, the rule the Snakemake workflow used to
   apply) and ``cave.nominal.void_ratio`` derived from ``mine.bulk_porosity``;
4. :func:`cavefrag.config.semantics.check_semantics`: each domain's own checks, in order.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

import jsonschema

from cavefrag.config.defaults import derive_report_months, derive_void_ratio, fill_schema_defaults
from cavefrag.config.semantics import check_semantics
from cavefrag.config.structure import check_nesting, first_non_finite, non_finite_message
from cavefrag.core.errors import ConfigError, key_value
from cavefrag.core.schema import load_schema

_BOUNDS = frozenset({"minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"})


def validate_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """Validate ``config`` against the schema and the semantic rules; return a copy with defaults."""
    cfg = copy.deepcopy(dict(config))
    validate_in_place(cfg)
    return cfg


def validate_in_place(cfg: dict[str, Any]) -> None:
    """Validate ``cfg`` and fill its defaults in place; :class:`ConfigError` on the first problem."""
    try:
        check_nesting(cfg)
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc
    schema = load_schema()
    validator_cls = jsonschema.validators.validator_for(schema)
    error = jsonschema.exceptions.best_match(validator_cls(schema).iter_errors(cfg))
    if error is not None:
        raise ConfigError(_describe(error))
    bad = first_non_finite(cfg)
    if bad is not None:
        raise ConfigError(non_finite_message(*bad))
    try:
        derive_report_months(cfg)
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc
    fill_schema_defaults(cfg, schema)
    derive_void_ratio(cfg)
    check_semantics(cfg)


def _describe(error: jsonschema.exceptions.ValidationError) -> str:
    key = _dotted(error.absolute_path) or "<top level>"
    value = error.instance
    if error.validator in _BOUNDS and isinstance(value, float) and not math.isfinite(value):
        return non_finite_message(key, value)  # not "inf is greater than the maximum of 100"
    return f"{key_value(key, value)}: {error.message}"


def _dotted(path: Any) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out
