"""Config checks of the comminution sections a schema cannot express (size classes, primary PSD, devices).

Each raises ``ValueError`` naming the key and the value; :mod:`cavefrag.config.semantics` runs them."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from cavefrag.core.errors import key_value
from cavefrag.core.stages import RESERVED_STAGES

MAX_SIZE_CLASSES = 200
"""Most size classes (pan included) a sieve series may have. The breakage models build n × n
product-passing and appearance matrices: measured peak ≈ 5 n² float64 (8 B) for one element per
breakage event and ≈ 2.7 n² per element for the 2048-element chunks of
:func:`cavefrag.comminution.breakage.impact_breakage`. At n = 200 that is 1.6 MB for one element and
≈ 1.8 GB for a full chunk; 14 000 classes would need ≈ 8 GB for a single element. 200 classes is also
the longest table the schema accepts and spans 4 m to 0.23 mm even at the finest ratio (1.05)."""


def size_class_count(size_classes: Mapping[str, Any]) -> int:
    """Number of classes (pan included) of :func:`cavefrag.comminution.psd.sieve_series`, from logs only.

    Nothing is allocated, and a ``bottom_m`` so small that ``top_m / bottom_m`` overflows still counts.
    """
    top, bottom, ratio = (float(size_classes[k]) for k in ("top_m", "bottom_m", "ratio"))
    if not (top > 0.0 and bottom > 0.0 and ratio > 1.0):
        raise ValueError(f"size class count needs top_m, bottom_m > 0 and ratio > 1, got {size_classes}")
    quotient = top / bottom
    span = math.log(quotient) if math.isfinite(quotient) else math.log(top) - math.log(bottom)
    return max(math.ceil(span / math.log(ratio) - 1e-9), 0) + 1


def check_size_class_count(size_classes: Mapping[str, Any]) -> None:
    count = size_class_count(size_classes)
    if count > MAX_SIZE_CLASSES:
        raise ValueError(
            f"{key_value('size_classes.bottom_m', size_classes['bottom_m'])}: gives {count} size classes "
            f"from top_m = {size_classes['top_m']!r} at ratio = {size_classes['ratio']!r}, more than the "
            f"limit of {MAX_SIZE_CLASSES} (raise bottom_m or ratio)"
        )


def check_primary_below_top(primary: Mapping[str, Any], top_m: float) -> None:
    """Every primary size must lie below the top sieve (else its excess would sit in the top class)."""
    for key in ("x50_m", "xmax_m"):
        if key in primary and primary[key] >= top_m:
            raise ValueError(
                f"{key_value(f'primary_psd.{key}', primary[key])}: must be below size_classes.top_m "
                f"= {top_m!r}"
            )
    sizes = primary.get("size_m", []) if primary.get("model") == "table" else []
    for index, size in enumerate(sizes):
        if size > top_m:
            raise ValueError(
                f"{key_value(f'primary_psd.size_m[{index}]', size)}: must not exceed size_classes.top_m "
                f"= {top_m!r} (the excess would be lumped into the top class)"
            )


def check_device_names(
    devices: Sequence[Mapping[str, Any]], prefix: str = "circuit.devices", seen: dict[str, str] | None = None
) -> None:
    """Device names (oversize devices included) are unique and none is a workflow stage."""
    seen = {} if seen is None else seen
    for index, spec in enumerate(devices):
        key, name = f"{prefix}[{index}].name", spec.get("name")
        if name in RESERVED_STAGES:
            raise ValueError(
                f"{key_value(key, name)}: is the name of a workflow stage "
                f"(reserved: {', '.join(RESERVED_STAGES)})"
            )
        if name in seen:
            raise ValueError(f"{key_value(key, name)}: duplicate device name (first used at {seen[name]})")
        seen[str(name)] = key
        check_device_names(spec.get("oversize", []), f"{prefix}[{index}].oversize", seen)
