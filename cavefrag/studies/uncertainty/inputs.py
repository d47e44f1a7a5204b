"""The config's uncertain inputs (config ``uncertainty.inputs``), checked and resolved to numbers: each
key's allowed range (the schema's, narrowed where another key bounds it), its nominal (config) value
and its distribution, the derived ξ ones (``from_shear_cell``, ``from_backanalysis``) from the
shear-cell and back-analysis result files.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from cavefrag.core.errors import key_value
from cavefrag.shear_cell.study import cave_xi_b
from cavefrag.studies.uncertainty.distributions import (
    Distribution,
    Range,
    distribution_from_spec,
    posterior_distribution,
    within_range,
)
from cavefrag.studies.uncertainty.input_keys import (
    A_TIMES_B_KEY,
    DERIVED_XI,
    FIXED_INPUTS,
    XI_KEY,
    allowed_keys,
    device_label,
    devices_by_name,
)


@dataclass(frozen=True)
class UncertainInput:
    """An uncertain input: its key, chart label, allowed range, nominal (config) value, distribution."""

    key: str
    label: str
    allowed: Range
    nominal: float
    distribution: Distribution


def _schema_node(schema: Mapping[str, Any], node: Mapping[str, Any]) -> Mapping[str, Any]:
    """Follow a local ``$ref`` and a ``oneOf``'s numeric branch."""
    if "$ref" in node:
        node = schema["$defs"][node["$ref"].rsplit("/", 1)[-1]]
    for branch in node.get("oneOf", ()):
        resolved = _schema_node(schema, branch)
        if resolved.get("type") == "number":
            return resolved
    return node


def _range_of(node: Mapping[str, Any]) -> Range:
    low_open, high_open = "exclusiveMinimum" in node, "exclusiveMaximum" in node
    low = node.get("exclusiveMinimum", node.get("minimum", -math.inf))
    high = node.get("exclusiveMaximum", node.get("maximum", math.inf))
    return Range(float(low), float(high), low_open, high_open)


def key_range(schema: Mapping[str, Any], key: str) -> Range:
    """The schema's range of an input key (A·b: the product of the ranges of A and b)."""
    if key == A_TIMES_B_KEY:
        a, b = key_range(schema, "ore.a_pct"), key_range(schema, "ore.b_t_per_kwh")
        return Range(a.low * b.low, a.high * b.high, True, a.high_open or b.high_open)
    parts = key.split(".")
    if parts[0] == "circuit":
        node = schema["$defs"]["device"]["properties"][parts[2]]
    else:
        node = schema["properties"][parts[0]]
        for part in parts[1:]:
            node = _schema_node(schema, node)["properties"][part]
    return _range_of(_schema_node(schema, node))


def nominal_value(config: Mapping[str, Any], key: str) -> float | None:
    """The config's own value of an input key; None where it has no number (ξ = ``from_shear_cell``,
    known only after the shear-cell study; a key of another PSD model)."""
    if key == A_TIMES_B_KEY:
        return float(config["ore"]["a_pct"]) * float(config["ore"]["b_t_per_kwh"])
    parts = key.split(".")
    if parts[0] == "circuit":
        return float(devices_by_name(config["circuit"]["devices"])[parts[1]][parts[2]])
    node: Any = config
    for part in parts:
        node = node.get(part) if isinstance(node, Mapping) else None
    return float(node) if isinstance(node, int | float) and not isinstance(node, bool) else None


def derived_xi(
    xi_b: Mapping[str, Any] | None, backanalysis: Mapping[str, Any] | None
) -> dict[str, dict[str, Any]]:
    """The derived ξ distributions: ``from_shear_cell`` = mean and sd of the shear cell's ξ_B and its
    standard error (``xi_b.json``); ``from_backanalysis`` = the joint back-analysis's posterior
    (``xi_backanalysis.json`` → ``marginals``: ξ and every input fitted with it, each as
    :func:`posterior_distribution`, and the posterior correlations of ln ξ with each)."""
    out: dict[str, dict[str, Any]] = {}
    if xi_b is not None:
        mean, sd = cave_xi_b(xi_b)
        out["from_shear_cell"] = {"mean": mean, "sd": sd}
    if backanalysis is not None:
        if not backanalysis["identifiable"]:
            raise ValueError(
                f"{XI_KEY}: from_backanalysis needs an identified ξ, the back-analysis says: "
                f"{backanalysis['message']}"
            )
        out["from_backanalysis"] = {
            "posteriors": {
                key: posterior_distribution(m["values"], m["mass"])
                for key, m in backanalysis["marginals"].items()
            },
            "correlations": dict(backanalysis["correlations"]),
        }
    return out


def resolve_inputs(
    config: Mapping[str, Any],
    schema: Mapping[str, Any],
    *,
    xi_nominal: float | None = None,
    xi_derived: Mapping[str, Mapping[str, float]] | None = None,
) -> list[UncertainInput]:
    """The config's uncertain inputs, checked and resolved to numbers, in config order.

    ``xi_nominal``: ξ when the config's is ``from_shear_cell``; ``xi_derived``: ``{distribution:
    {mean, sd}}`` for ``from_backanalysis``/``from_shear_cell`` (at validation, before those files
    exist, placeholders within the range are used).
    """
    allowed = allowed_keys(config)
    derived = xi_derived or {kind: {"mean": 0.5, "sd": 0.0} for kind in DERIVED_XI}
    out = []
    _check_models(config, active_inputs(config))
    for key, spec in active_inputs(config).items():
        if key not in allowed:
            where = key_value(f"uncertainty.inputs.{key}", spec)
            device = key.split(".")[1] if key.startswith("circuit.") and key.count(".") == 2 else None
            if device is not None and device not in devices_by_name(config["circuit"]["devices"]):
                raise ValueError(
                    f"{where}: circuit.devices has no device {device!r}; set this input to null to drop it"
                )
            raise ValueError(f"{where}: unknown input; allowed: {', '.join(allowed)}")
        nominal = nominal_value(config, key)
        if key == XI_KEY and nominal is None:
            nominal = xi_nominal
        limits = _effective_range(config, key, key_range(schema, key))
        kind = spec["distribution"]
        dist = distribution_from_spec(key, spec, nominal, limits, derived.get(kind, {}))
        posteriors = derived.get("from_backanalysis", {}).get("posteriors", {})
        if key != XI_KEY and key in posteriors and xi_kind(config) == "from_backanalysis":
            dist = posteriors[key]  # fitted with ξ: the back-analysis has updated its prior
        dist = within_range(key, dist, limits)
        label = FIXED_INPUTS.get(key) or device_label(key)
        out.append(UncertainInput(key, label, limits, math.nan if nominal is None else nominal, dist))
    return out


def xi_kind(config: Mapping[str, Any]) -> str | None:
    return (active_inputs(config).get(XI_KEY) or {}).get("distribution")


def _effective_range(config: Mapping[str, Any], key: str, allowed: Range) -> Range:
    """The schema's range, narrowed where another key bounds this one: x50 below the top sieve (and
    the Swebrec xmax)."""
    if key != "primary_psd.x50_m":
        return allowed
    ceiling = min(
        float(config["size_classes"]["top_m"]), float(config["primary_psd"].get("xmax_m", math.inf))
    )
    if ceiling < allowed.high:
        return Range(allowed.low, ceiling, allowed.low_open, True)
    return allowed


def active_inputs(config: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    """The uncertain inputs of the config (an input set to null by an overlay is not uncertain)."""
    return {key: spec for key, spec in config["uncertainty"]["inputs"].items() if spec is not None}


def _check_models(config: Mapping[str, Any], inputs: Mapping[str, Mapping[str, Any]]) -> None:
    """Inputs that need a model choice the config does not make (checked before their values)."""
    model = config["primary_psd"]["model"]
    needs = {
        "primary_psd.n": ("rosin_rammler",),
        "primary_psd.b": ("swebrec",),
        "primary_psd.x50_m": ("rosin_rammler", "swebrec"),
    }
    for key, models in needs.items():
        if key in inputs and model not in models:
            raise ValueError(
                f"{key_value(f'uncertainty.inputs.{key}', inputs[key])}: primary_psd.model is "
                f"{model!r}, this input needs {' or '.join(models)}; set it to null to drop it"
            )
    if "cave.air_gap_m" in inputs and config["cave"].get("air_gap_table"):
        raise ValueError(
            f"{key_value('uncertainty.inputs.cave.air_gap_m', inputs['cave.air_gap_m'])}: cave.air_gap_table "
            "replaces air_gap_m; an uncertain air gap needs a constant one (or set this input to null)"
        )
    if A_TIMES_B_KEY in inputs and "ore.a_pct" in inputs:
        raise ValueError(
            f"{key_value(f'uncertainty.inputs.{A_TIMES_B_KEY}', inputs[A_TIMES_B_KEY])}: give A·b or A "
            "(ore.a_pct), not both"
        )


__all__ = [
    "UncertainInput",
    "active_inputs",
    "derived_xi",
    "key_range",
    "nominal_value",
    "resolve_inputs",
    "xi_kind",
]
