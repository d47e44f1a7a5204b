"""The fields of the handling-circuit device dataclasses (in ``devices`` and ``drops``).

Checked on construction (name, ore, appearance convention, numeric fields, elementwise for arrays);
a device's feed checked against its array fields (they must broadcast to the feed's leading shape);
and a device taken at some rows of a batch (its array fields, its ore's and its oversize devices',
at those rows), so each row runs with its own parameters.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.appearance import check_convention
from cavefrag.comminution.batch import broadcasts
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.psd import SizeGrid, check_psd
from cavefrag.core import checks


def label(device: Any) -> str:
    return f"{getattr(device, 'kind', 'device')} {getattr(device, 'name', '?')!r}"


def check_name(device: Any) -> None:
    if not isinstance(device.name, str) or not device.name:
        raise ValueError(f"{device.kind} name must be a non-empty string, got {device.name!r}")


def _check_ore(device: Any) -> None:
    if not isinstance(device.ore, OreBreakage):
        raise ValueError(f"{label(device)}: ore must be an OreBreakage, got {device.ore!r}")


def check_breaking_device(device: Any, event: str) -> None:
    """Name and ore of a device that breaks rock, and its appearance convention resolved: ``None``
    takes the ore's choice for the ``event`` kind (``"crushers"`` or ``"low_energy"``)."""
    check_name(device)
    _check_ore(device)
    default = getattr(device.ore.appearance, event)
    name = default if device.appearance is None else device.appearance
    try:
        object.__setattr__(device, "appearance", check_convention(name))
    except ValueError as exc:
        raise ValueError(f"{label(device)}: {exc}") from None


def is_device(obj: Any) -> bool:
    return isinstance(getattr(obj, "name", None), str) and callable(getattr(obj, "apply", None))


def check_number_field(device: Any, key: str, **bounds: Any) -> None:
    """Check the numeric field ``key`` of ``device`` (:func:`cavefrag.core.checks.number_or_array`, an array
    elementwise); store it as a float or a read-only float array."""
    try:
        value = checks.number_or_array(key, getattr(device, key), **bounds)
    except ValueError as exc:
        raise ValueError(f"{label(device)}: {exc}") from None
    object.__setattr__(device, key, value)


def checked_feed(grid: SizeGrid, retained: ArrayLike, device: Any) -> NDArray[np.float64]:
    """The device's feed checked as PSDs (..., n); its array parameters must broadcast to (...)."""
    psd = check_psd(retained, f"{label(device)} feed")
    if psd.shape[-1:] != (grid.n,):
        raise ValueError(
            f"{label(device)}: feed must be PSDs with {grid.n} classes on the last axis, "
            f"got shape {psd.shape}"
        )
    check_lead(device, psd.shape[:-1])
    return np.ascontiguousarray(psd)  # rows contiguous: each row's sums as for that row alone


@functools.cache
def _field_names(kind: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(kind)) if dataclasses.is_dataclass(kind) else ()


def _array_parameters(device: Any) -> Iterator[tuple[str, NDArray[np.float64]]]:
    """The array-valued parameters of a device dataclass and of its ore, as ``(key, array)``."""
    for name in _field_names(type(device)):
        value = getattr(device, name)
        if isinstance(value, np.ndarray):
            yield name, value
        elif isinstance(value, OreBreakage):
            for key, ore_value in _ore_parameters(value):
                if isinstance(ore_value, np.ndarray):
                    yield f"ore {key}", ore_value


def _ore_parameters(ore: OreBreakage) -> tuple[tuple[str, Any], ...]:
    return (("a_pct", ore.a_pct), ("b_t_per_kwh", ore.b_t_per_kwh), ("t_family.scale", ore.t_family.scale))


def check_lead(device: Any, lead: tuple[int, ...]) -> None:
    """Every array parameter of ``device`` (and of its oversize devices) broadcasts to ``lead``."""
    for key, value in _array_parameters(device):
        if not broadcasts(value.shape, lead):
            raise ValueError(
                f"{label(device)}: {key} has shape {value.shape}, which does not broadcast to "
                f"the feed's leading shape {lead}"
            )
    for inner in getattr(device, "oversize", ()):
        check_lead(inner, lead)


def take_rows(device: Any, lead: tuple[int, ...], rows: NDArray[np.intp]) -> Any:
    """``device`` for the flat rows ``rows`` of a batch of leading shape ``lead``: its array parameters
    (its ore's and its oversize devices' too) broadcast to ``lead``, flattened and taken at ``rows``."""
    if not dataclasses.is_dataclass(device):
        return device

    def take(value: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.broadcast_to(value, lead).reshape(-1)[rows]

    changes: dict[str, Any] = {}
    for f in dataclasses.fields(device):
        if not f.init:
            continue
        value = getattr(device, f.name)
        if isinstance(value, np.ndarray):
            changes[f.name] = take(value)
        elif isinstance(value, OreBreakage):
            ore_changes = {key: take(v) for key, v in _ore_parameters(value) if isinstance(v, np.ndarray)}
            if ore_changes:
                changes[f.name] = value.with_values(
                    a_pct=ore_changes.get("a_pct"),
                    b_t_per_kwh=ore_changes.get("b_t_per_kwh"),
                    t_family_scale=ore_changes.get("t_family.scale"),
                )
        elif f.name == "oversize":
            inner = tuple(take_rows(d, lead, rows) for d in value)
            if any(a is not b for a, b in zip(inner, value, strict=True)):
                changes[f.name] = inner
    return dataclasses.replace(device, **changes) if changes else device  # type: ignore[type-var]


__all__ = [
    "check_breaking_device",
    "check_lead",
    "check_name",
    "check_number_field",
    "checked_feed",
    "is_device",
    "label",
    "take_rows",
]
