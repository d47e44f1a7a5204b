"""Handling-circuit flowsheet: devices built from config and run in order (docs/design.md §8).

The device models are in :mod:`cavefrag.comminution.devices`; this module turns the config's ordered
``circuit.devices`` list into device objects and runs a PSD through them, checking mass at every step.

Batches: a spec's numeric values may be NumPy arrays (shape (S,) for S sampled parameter sets) and
the ore may carry array A, b and t-family scale (:meth:`OreBreakage.with_values`); the feed is then
(S, n) (or any (..., n) the arrays broadcast to) and every row runs through its own parameters, bit
for bit as a run of that row alone (Whiten 1972, 1974; Napier-Munn et al. 1996 for the devices).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.devices import Crusher, Device, Screen, device_names
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from cavefrag.comminution.mass_balance import conserve_mass
from cavefrag.comminution.psd import SizeGrid, check_psd

_KEYS: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {
    "screen": (("d50c_m", "alpha"), {"bypass": 0.0, "oversize": ()}),
    "crusher": (("k1_m", "k2_m", "t10_pct"), {"k3": 2.3, "appearance": None}),
    "transfer": (("drop_height_m",), {"count": 1, "appearance": None}),
    "bin": ((), {"drop_height_m": 0.0, "appearance": None}),
    "stockpile": ((), {"drop_height_m": 0.0, "appearance": None}),
}
"""Per type (grizzly = screen): required keys besides ``type``/``name``; optional keys, defaults.

``appearance`` ``None`` means the ore's choice (``ore.appearance.crushers`` for a crusher,
``ore.appearance.low_energy`` for a drop); a device key overrides it for that device.
"""


def _kwargs(spec: Mapping[str, Any], kind: str) -> dict[str, Any]:
    required, optional = _KEYS[kind]
    label = f"{spec['type']} {spec['name']!r}" if "name" in spec else f"unnamed {spec['type']}"
    allowed = ("name", *required, *optional)
    for key in ("name", *required):
        if key not in spec:
            raise ValueError(f"{label}: missing key {key!r} (keys: {', '.join(allowed)})")
    for key in spec:
        if key != "type" and key not in allowed:
            raise ValueError(f"{label}: unexpected key {key!r} (allowed: {', '.join(allowed)})")
    return {**optional, **{k: v for k, v in spec.items() if k != "type"}}


def _build_screen(spec: Mapping[str, Any], ore: OreBreakage) -> Screen:
    kwargs = _kwargs(spec, "screen")
    over = kwargs.pop("oversize")
    if not isinstance(over, (list, tuple)):
        raise ValueError(f"{spec['type']} {spec['name']!r}: oversize must be a list, got {over!r}")
    return Screen(**kwargs, oversize=tuple(build_device(s, ore) for s in over))


def _build_crusher(spec: Mapping[str, Any], ore: OreBreakage) -> Crusher:
    return Crusher(**_kwargs(spec, "crusher"), ore=ore)


def _build_transfer(spec: Mapping[str, Any], ore: OreBreakage) -> TransferPoint:
    return TransferPoint(**_kwargs(spec, "transfer"), ore=ore)


def _build_bin(spec: Mapping[str, Any], ore: OreBreakage) -> OreBin:
    return OreBin(**_kwargs(spec, "bin"), ore=ore)


def _build_stockpile(spec: Mapping[str, Any], ore: OreBreakage) -> Stockpile:
    return Stockpile(**_kwargs(spec, "stockpile"), ore=ore)


DEVICE_TYPES: dict[str, Callable[[Mapping[str, Any], OreBreakage], Device]] = {
    "screen": _build_screen,
    "grizzly": _build_screen,
    "crusher": _build_crusher,
    "transfer": _build_transfer,
    "bin": _build_bin,
    "stockpile": _build_stockpile,
}
"""Config type name → builder ``(spec, ore) -> Device``."""


def build_device(spec: Mapping[str, Any], ore: OreBreakage) -> Device:
    """One device from a config mapping: ``type``, ``name`` and the type's keys (``_KEYS``)."""
    if not isinstance(spec, Mapping):
        raise ValueError(f"device spec must be a mapping, got {spec!r}")
    label = f"device {spec['name']!r}" if "name" in spec else "device spec"
    if "type" not in spec:
        raise ValueError(f"{label}: missing key 'type' (one of {', '.join(DEVICE_TYPES)})")
    kind = spec["type"]
    if not isinstance(kind, str) or kind not in DEVICE_TYPES:
        raise ValueError(f"{label}: unknown device type {kind!r}; allowed types: {', '.join(DEVICE_TYPES)}")
    return DEVICE_TYPES[kind](spec, ore)


def build_flowsheet(specs: Sequence[Mapping[str, Any]], ore: OreBreakage) -> tuple[Device, ...]:
    """Devices in flowsheet order; every name (oversize devices included) must be unique.

    Numeric spec values may be floats or NumPy arrays (checked elementwise), the ore a batch ore.
    """
    if isinstance(specs, (str, bytes, Mapping)) or not isinstance(specs, Sequence):
        raise ValueError(f"flowsheet must be a list of device specs, got {specs!r}")
    devices = tuple(build_device(spec, ore) for spec in specs)
    seen: set[str] = set()
    for name in device_names(devices):
        if name in seen:
            raise ValueError(f"duplicate device name {name!r} in flowsheet")
        seen.add(name)
    return devices


def run_flowsheet(
    grid: SizeGrid, feed: ArrayLike, devices: Sequence[Device]
) -> list[tuple[str, NDArray[np.float64]]]:
    """Apply ``devices`` in order: ``[(name, PSD after that device), …]`` (feed not included).

    ``feed`` is one PSD (n,) or a batch (..., n); the devices' array parameters broadcast to its
    leading shape. The feed and every output are checked row by row; an output row may differ from
    its input's mass by at most ``MASS_TOLERANCE`` (then it is renormalised), else ``ValueError``.
    """
    psd = np.ascontiguousarray(check_psd(feed, "feed"))  # each row's sums as that row's alone
    if psd.shape[-1:] != (grid.n,):
        raise ValueError(f"feed must be PSDs with {grid.n} classes on the last axis, got shape {psd.shape}")
    out: list[tuple[str, NDArray[np.float64]]] = []
    for device in devices:
        psd = conserve_mass(device.apply(grid, psd), psd.sum(axis=-1), f"device {device.name!r}")
        out.append((device.name, psd))
    return out


__all__ = ["DEVICE_TYPES", "build_device", "build_flowsheet", "run_flowsheet"]
