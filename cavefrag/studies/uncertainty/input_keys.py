"""Which config keys may be uncertain (config ``uncertainty.inputs``), with their chart labels.

Every input is a config key (``ore.a_pct``, ``circuit.gyratory.k1_m`` …) in that key's own unit, plus
one derived key, ``ore.a_times_b`` (A·b, the JK hardness; A = A·b / b). A circuit device's parameters
may be uncertain by its type (:data:`CIRCUIT_KEYS`), oversize devices (e.g. a rock breaker) included.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

Z_95 = 1.959963984540054
"""Two-sided 95 % normal quantile: the ξ back-analysis interval is ξ ± 1.96 sd in the normal reading."""
XI_KEY = "cave.shear_efficiency_xi"
A_TIMES_B_KEY = "ore.a_times_b"
DERIVED_XI = ("from_backanalysis", "from_shear_cell")
CIRCUIT_KEYS = {"screen": ("d50c_m",), "grizzly": ("d50c_m",), "crusher": ("k1_m", "k2_m", "t10_pct")}
"""Device parameters that may be uncertain, per device type."""

FIXED_INPUTS: dict[str, str] = {
    XI_KEY: "shear efficiency ξ (-)",
    "ore.a_pct": "JK A (%)",
    "ore.b_t_per_kwh": "JK b (t/kWh)",
    A_TIMES_B_KEY: "JK A·b (% t/kWh)",
    "ore.t_family.scale": "t-family scale s (-)",
    "ore.hardin.strength_pa": "Hardin strength σ_s (Pa)",
    "ore.hardin.n_b": "Hardin exponent n_b (-)",
    "primary_psd.x50_m": "primary x50 (m)",
    "primary_psd.n": "primary Rosin–Rammler n (-)",
    "primary_psd.b": "primary Swebrec b (-)",
    "cave.air_gap_m": "air gap (m)",
    "mine.bulk_porosity": "bulk porosity (-)",
}
"""The inputs that are not circuit devices, with their chart labels (unit in brackets)."""


def devices_by_name(devices: Sequence[Mapping[str, Any]]) -> dict[str, Mapping[str, Any]]:
    """Every device of the circuit by name, oversize devices (e.g. a rock breaker) included."""
    out: dict[str, Mapping[str, Any]] = {}
    for device in devices:
        out[device["name"]] = device
        out.update(devices_by_name(device.get("oversize", ())))
    return out


def allowed_keys(config: Mapping[str, Any]) -> list[str]:
    """Every input key this config may make uncertain."""
    keys = list(FIXED_INPUTS)
    for name, device in devices_by_name(config["circuit"]["devices"]).items():
        keys += [f"circuit.{name}.{k}" for k in CIRCUIT_KEYS.get(device["type"], ())]
    return keys


def device_label(key: str) -> str:
    """The chart label of a device input ``circuit.<device>.<parameter>`` (unit in brackets)."""
    _, device, name = key.split(".")
    unit = {"d50c_m": "d50c (m)", "k1_m": "K1 (m)", "k2_m": "K2 (m)", "t10_pct": "t10 (%)"}[name]
    return f"{device} {unit}"


__all__ = [
    "A_TIMES_B_KEY",
    "CIRCUIT_KEYS",
    "DERIVED_XI",
    "FIXED_INPUTS",
    "XI_KEY",
    "Z_95",
    "allowed_keys",
    "device_label",
    "devices_by_name",
]
