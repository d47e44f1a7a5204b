"""Handling-circuit devices that break the stream by falls: transfer points, ore bins, stockpiles.

Each drop breaks the stream once by JK impact breakage at E = g·H
(:func:`cavefrag.comminution.breakage.impact_breakage`, Napier-Munn et al. 1996) under the device's
``appearance`` convention, left ``None`` the ore's ``appearance.low_energy`` (docs/t_family_conventions.md).
They are :class:`~cavefrag.comminution.devices.Device` s: ``apply(grid, retained) -> retained`` on PSDs
(..., n), mass kept row by row; ``drop_height_m`` may be an array broadcasting to the feed's leading
shape (a batch of sampled parameter sets), each row then bit for bit as alone.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.device_fields import check_breaking_device, check_number_field, checked_feed, label
from cavefrag.comminution.energy import impact_specific_energy
from cavefrag.comminution.mass_balance import conserve_mass
from cavefrag.comminution.psd import SizeGrid


@dataclass(frozen=True, kw_only=True)
class TransferPoint:
    """Conveyor transfer or chute: ``count`` identical drops of ``drop_height_m`` in series.

    Each drop breaks the stream once by impact at E = g·H (J/kg) with the ore's t10(E), under
    ``appearance`` (default: the ore's ``appearance.low_energy``). ``drop_height_m`` may be an array
    broadcasting to the feed's leading shape; ``count`` is one integer for all rows.
    """

    kind: ClassVar[str] = "transfer"
    name: str
    ore: OreBreakage = field(repr=False, compare=False)
    drop_height_m: float | NDArray[np.float64]
    count: int = 1
    appearance: str | None = None

    def __post_init__(self) -> None:
        check_breaking_device(self, "low_energy")
        check_number_field(self, "drop_height_m", low=0.0)
        if isinstance(self.count, bool) or not isinstance(self.count, numbers.Integral):
            raise ValueError(f"{label(self)}: count must be an integer ≥ 1, got {self.count!r}")
        if self.count < 1:
            raise ValueError(f"{label(self)}: count must be ≥ 1, got {self.count!r}")
        object.__setattr__(self, "count", int(self.count))

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        return _drops(grid, checked_feed(grid, retained, self), self, self.drop_height_m, self.count)


@dataclass(frozen=True, kw_only=True)
class _Storage:
    """Pass-through store, broken once on filling by a fall of ``drop_height_m`` (0: unchanged).

    Segregation is not modelled: at steady state the discharge is the mass-weighted blend of
    what went in. The drop uses ``appearance`` (default: the ore's ``appearance.low_energy``);
    ``drop_height_m`` may be an array broadcasting to the feed's leading shape.
    """

    kind: ClassVar[str] = "storage"
    name: str
    ore: OreBreakage = field(repr=False, compare=False)
    drop_height_m: float | NDArray[np.float64] = 0.0
    appearance: str | None = None

    def __post_init__(self) -> None:
        check_breaking_device(self, "low_energy")
        check_number_field(self, "drop_height_m", low=0.0)

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        return _drops(grid, checked_feed(grid, retained, self), self, self.drop_height_m, 1)


@dataclass(frozen=True, kw_only=True)
class OreBin(_Storage):
    """Ore bin (surge bin): pass-through with an optional filling drop; segregation not modelled."""

    kind: ClassVar[str] = "bin"


@dataclass(frozen=True, kw_only=True)
class Stockpile(_Storage):
    """Stockpile: pass-through with an optional filling drop; segregation not modelled."""

    kind: ClassVar[str] = "stockpile"


def _drops(
    grid: SizeGrid,
    feed: NDArray[np.float64],
    device: Any,
    height_m: float | NDArray[np.float64],
    count: int,
) -> NDArray[np.float64]:
    """``count`` impact drops of ``height_m`` (per row); rows with a zero height come out as the feed."""
    if np.all(height_m == 0.0) if isinstance(height_m, np.ndarray) else height_m == 0.0:
        return feed.copy()
    energy = impact_specific_energy(height_m)
    psd = feed
    for _ in range(count):
        psd = impact_breakage(grid, psd, energy, device.ore, convention=device.appearance)
    out = conserve_mass(psd, feed.sum(axis=-1), label(device))
    if isinstance(height_m, np.ndarray):  # as the scalar path: no drop, no change (not even round-off)
        out = np.where(np.broadcast_to(height_m == 0.0, feed.shape[:-1])[..., None], feed, out)
    return out


__all__ = ["OreBin", "Stockpile", "TransferPoint"]
