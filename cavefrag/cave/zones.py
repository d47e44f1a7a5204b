"""Flow zones of the caved rock: plug flow, shearing, stagnant (paper §4, Fig. 5).

The DEM runs on an accelerated clock, so every rate here is per *month of draw* (draw month = mass drawn /
draw rate), not per DEM second: over a sample interval the shear rate is Δγ/Δmonth (Δγ the equivalent
shear strain increment, :func:`cavefrag.cave.kinematics.shear_strain_increment`) and the speed is
|Δx|/Δmonth.

Classification of one interval (codes index :data:`ZONES`):

* ``shearing`` if shear rate ≥ ``shear_rate_per_month``;
* else ``plug`` if speed ≥ ``speed_m_per_month`` (moving, but nearly rigidly);
* else ``stagnant``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.core import checks

ZONES: tuple[str, ...] = ("plug", "shearing", "stagnant")
PLUG, SHEARING, STAGNANT = 0, 1, 2

_KEYS = ("shear_rate_per_month", "speed_m_per_month")


@dataclass(frozen=True)
class ZoneThresholds:
    """Zone thresholds: shear rate (1/month of draw) and speed (m/month of draw), both finite and > 0."""

    shear_rate_per_month: float
    speed_m_per_month: float

    def __post_init__(self) -> None:
        for key in _KEYS:
            object.__setattr__(self, key, checks.positive(key, getattr(self, key)))

    @classmethod
    def from_config(cls, mapping: Mapping[str, Any]) -> ZoneThresholds:
        """Thresholds from a mapping with exactly the keys shear_rate_per_month and speed_m_per_month."""
        missing = [k for k in _KEYS if k not in mapping]
        unknown = sorted(str(k) for k in mapping if k not in _KEYS)
        if missing or unknown:
            raise ValueError(f"zone thresholds: missing keys {missing}, unknown keys {unknown}")
        return cls(mapping["shear_rate_per_month"], mapping["speed_m_per_month"])

    def as_attrs(self) -> dict[str, float]:
        """The thresholds as HDF5-ready attributes, prefixed ``zone_``."""
        return {f"zone_{key}": float(getattr(self, key)) for key in _KEYS}


def classify_zones(
    shear_rate_per_month: ArrayLike, speed_m_per_month: ArrayLike, thresholds: ZoneThresholds
) -> NDArray[np.int8]:
    """Zone code (index into :data:`ZONES`) of each interval; rule in the module docstring.

    Rates must be finite and ≥ 0; the two arrays broadcast together.
    """
    rate = np.asarray(shear_rate_per_month, dtype=float)
    speed = np.asarray(speed_m_per_month, dtype=float)
    for name, values in (("shear_rate_per_month", rate), ("speed_m_per_month", speed)):
        bad = ~(np.isfinite(values) & (values >= 0.0))
        if np.any(bad):
            raise ValueError(f"{name} must be finite and ≥ 0, got {float(values[bad].flat[0])!r}")
    rate, speed = np.broadcast_arrays(rate, speed)
    codes = np.full(rate.shape, STAGNANT, dtype=np.int8)
    codes[speed >= thresholds.speed_m_per_month] = PLUG
    codes[rate >= thresholds.shear_rate_per_month] = SHEARING
    return codes
