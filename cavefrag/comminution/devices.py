"""Handling-circuit devices between drawpoint and SAG-mill feed (the flowsheet is in ``circuit``).

Every device maps PSDs (retained mass fractions on a :class:`~cavefrag.comminution.psd.SizeGrid`, shape
``(..., n)``: one PSD or a batch of them) to PSDs with the same mass, row by row:
``apply(grid, retained) -> retained``. Models, after Napier-Munn et al. (1996):

* :class:`Screen` (also the grizzly): Whiten efficiency curve with bypass, optional devices on the
  oversize (e.g. a rock breaker) before it rejoins the undersize.
* :class:`Crusher`: Whiten (1972, 1974) / Andersen classification-breakage crusher model.
* :class:`~cavefrag.comminution.drops.TransferPoint`, :class:`~cavefrag.comminution.drops.OreBin`,
  :class:`~cavefrag.comminution.drops.Stockpile` (in :mod:`cavefrag.comminution.drops`): drops broken
  by JK impact breakage at E = g·H (:func:`cavefrag.comminution.breakage.impact_breakage`).

This module holds the :class:`Device` protocol, the screen and the crusher; the checks of the device
fields and a device's rows of a batch are in :mod:`cavefrag.comminution.device_fields`, the mass
balance in :mod:`cavefrag.comminution.mass_balance`.

Each breaking device has an ``appearance`` convention (``t1_knot`` or ``no_t1_knot``,
docs/t_family_conventions.md); left ``None`` it takes the ore's ``appearance.crushers`` (crusher)
or ``appearance.low_energy`` (drops).

Batches (an uncertainty study's sampled parameter sets): every numeric device field (and the ore's
A, b and t-family scale) may be a NumPy array broadcasting to the leading shape ``retained.shape[:-1]``
of the feed; row k of a batch then comes out bit for bit as the device with row k's scalar values
applied to row k's feed. Validation is elementwise, naming the first offending value. Device
dataclasses holding arrays are neither comparable nor hashable; nothing here relies on either.

References: Whiten, W. J. (1972) The simulation of crushing plants with models developed using
multiple spline regression, J. S. Afr. Inst. Min. Metall. 72, 257–264. Whiten, W. J. (1974) A matrix
theory of comminution machines, Chem. Eng. Sci. 29, 589–599. Napier-Munn, T. J., Morrell, S.,
Morrison, R. D., Kojovic, T. (1996) Mineral Comminution Circuits: Their Operation and Optimisation,
JKMRC Monograph Series, Brisbane.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.appearance import appearance_matrix
from cavefrag.comminution.batch import at_index, elementwise_power, first_index, trailing_axes
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.device_fields import (
    check_breaking_device,
    check_name,
    check_number_field,
    checked_feed,
    is_device,
    label,
    take_rows,
)
from cavefrag.comminution.mass_balance import conserve_mass
from cavefrag.comminution.psd import SizeGrid


class Device(Protocol):
    """A handling-circuit device: a name and a mass-conserving PSD → PSD map on (..., n) arrays."""

    @property
    def name(self) -> str: ...

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]: ...


def device_names(devices: Sequence[Device]) -> Iterator[str]:
    """Every device's name in order, each followed by those of its oversize devices."""
    for device in devices:
        yield device.name
        yield from device_names(getattr(device, "oversize", ()))


@dataclass(frozen=True, kw_only=True)
class Screen:
    """Screen or grizzly with Whiten's efficiency curve plus bypass (Napier-Munn et al. 1996).

    Fraction of class i reporting to oversize, x = d_i/d50c with d_i the representative size:
    E(x) = bypass + (1 − bypass)·(e^{αx} − 1)/(e^{αx} + e^{α} − 2), so E → bypass for fines,
    E → 1 for coarse and E(1) = (1 + bypass)/2. ``bypass`` is the fraction of fines misplaced to
    oversize. The renormalised oversize passes through ``oversize`` devices in order (e.g. a rock
    breaker) and rejoins the undersize; with none, :meth:`apply` returns the feed. ``d50c_m``,
    ``alpha`` and ``bypass`` may be arrays broadcasting to the feed's leading shape.
    """

    kind: ClassVar[str] = "screen"
    name: str
    d50c_m: float | NDArray[np.float64]
    alpha: float | NDArray[np.float64]
    bypass: float | NDArray[np.float64] = 0.0
    oversize: tuple[Device, ...] = ()

    def __post_init__(self) -> None:
        check_name(self)
        check_number_field(self, "d50c_m", low=0.0, low_open=True)
        check_number_field(self, "alpha", low=0.0, low_open=True)
        check_number_field(self, "bypass", low=0.0, high=1.0, high_open=True)
        devices = self.oversize
        if not isinstance(devices, (list, tuple)) or not all(is_device(d) for d in devices):
            raise ValueError(f"{label(self)}: oversize must be a sequence of devices, got {devices!r}")
        object.__setattr__(self, "oversize", tuple(devices))

    def efficiency(self, size_m: ArrayLike) -> NDArray[np.float64]:
        """Fraction to oversize at ``size_m``; overflow-safe (divided through by e^{αx}).

        With array parameters (shape P) the sizes run along new trailing axes: shape (*P, *size.shape).
        """
        size = np.asarray(size_m, dtype=float)
        d50c, a, bypass = (trailing_axes(v, size.ndim) for v in (self.d50c_m, self.alpha, self.bypass))
        x = size / d50c
        with np.errstate(over="ignore"):  # e^{α(1−x)} → ∞ for fines: Whiten term → 0
            whiten = -np.expm1(-a * x) / (np.expm1(a * (1.0 - x)) - 2.0 * np.expm1(-a * x))
        return np.clip(bypass + (1.0 - bypass) * whiten, 0.0, 1.0)

    def split(self, grid: SizeGrid, retained: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Mass-weighted (unnormalised) ``(undersize, oversize)`` per row; they add up to the feed."""
        feed = checked_feed(grid, retained, self)
        over = self.efficiency(grid.representative_m) * feed
        return feed - over, over

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        """Undersize plus the oversize after the ``oversize`` devices.

        Each row's oversize is renormalised to unit mass for the oversize devices and scaled back;
        rows with no oversize mass skip them (only the other rows, with their parameters, are
        passed on).
        """
        feed = checked_feed(grid, retained, self)
        under, over = self.split(grid, feed)
        if self.oversize:
            over = self._through_oversize(grid, over)
        return conserve_mass(under + over, feed.sum(axis=-1), label(self))

    def _through_oversize(self, grid: SizeGrid, over: NDArray[np.float64]) -> NDArray[np.float64]:
        mass = over.sum(axis=-1)
        has_mass = mass > 0.0
        if np.all(has_mass):
            stream = over / mass[..., None]
            for device in self.oversize:
                stream = device.apply(grid, stream)
            return mass[..., None] * stream
        if not np.any(has_mass):
            return over
        lead = over.shape[:-1]
        rows = np.flatnonzero(has_mass)
        flat_over, flat_mass = over.reshape(-1, grid.n), mass.reshape(-1)
        stream = flat_over[rows] / flat_mass[rows, None]
        for device in self.oversize:
            stream = take_rows(device, lead, rows).apply(grid, stream)
        out = flat_over.copy()
        out[rows] = flat_mass[rows, None] * stream
        return out.reshape(over.shape)


Grizzly = Screen
"""A grizzly is a coarse screen (type name ``"grizzly"``)."""


@dataclass(frozen=True, kw_only=True)
class Crusher:
    """Whiten (1972, 1974) / Andersen crusher: P = (I − C)(I − B C)⁻¹ F.

    Classification C(x) = 0 for x ≤ K1, 1 − ((K2 − x)/(K2 − K1))^{K3} for K1 < x < K2 and 1 for
    x ≥ K2 (x = representative size). B = appearance matrix at one t10 for every class, built
    with ``appearance`` (default: the ore's ``appearance.crushers``, ``t1_knot``, the convention of
    the JK-style tools that calibrate crusher t10). The pan is never classified for breakage (its
    breakage stays in the pan). I − BC is lower triangular and is solved by forward substitution
    (:meth:`apply`): all terms are non-negative, and feed entirely below K1 comes out exactly
    unchanged (Napier-Munn et al. 1996). K1 < K2 is required (K1 = K2 is refused); K1 ≈ K2 is the
    sharp classifier limit. ``k1_m``, ``k2_m``, ``k3`` and ``t10_pct`` may be arrays broadcasting
    to the feed's leading shape (K1 < K2 elementwise); B is then built per row, with the ore's
    t-family scale per row too.
    """

    kind: ClassVar[str] = "crusher"
    name: str
    ore: OreBreakage = field(repr=False, compare=False)
    k1_m: float | NDArray[np.float64]
    k2_m: float | NDArray[np.float64]
    t10_pct: float | NDArray[np.float64]
    k3: float | NDArray[np.float64] = 2.3
    appearance: str | None = None

    def __post_init__(self) -> None:
        check_breaking_device(self, "crushers")
        check_number_field(self, "k1_m", low=0.0, low_open=True)
        check_number_field(self, "k2_m", low=0.0, low_open=True)
        check_number_field(self, "k3", low=0.0, low_open=True)
        check_number_field(self, "t10_pct", low=0.0, high=100.0, low_open=True)
        try:
            k1, k2 = np.broadcast_arrays(np.asarray(self.k1_m), np.asarray(self.k2_m))
        except ValueError:
            shapes = f"k1_m {np.shape(self.k1_m)} and k2_m {np.shape(self.k2_m)}"
            raise ValueError(f"{label(self)}: {shapes} do not broadcast together") from None
        if np.any(k1 >= k2):
            index = first_index(k1 >= k2)
            low, high = float(k1[index]), float(k2[index])
            raise ValueError(
                f"{label(self)}: k1_m ({low!r}) must be smaller than k2_m ({high!r}){at_index(index)}"
            )

    def classification(self, size_m: ArrayLike) -> NDArray[np.float64]:
        """Probability C(x) that a particle of size ``size_m`` is selected for breakage.

        (K2 − x) is clipped into [0, K2 − K1] before the division, so K1 ≈ K2 (a sharp classifier,
        even with a subnormal K2 − K1) neither overflows nor leaves [0, 1]. With array parameters
        (shape P) the sizes run along new trailing axes: shape (*P, *size.shape).
        """
        x = np.asarray(size_m, dtype=float)
        k1, k2, k3 = (trailing_axes(v, x.ndim) for v in (self.k1_m, self.k2_m, self.k3))
        span = k2 - k1  # > 0: k1_m < k2_m is checked on construction
        inner = np.clip(k2 - x, 0.0, span) / span
        return np.where(x <= k1, 0.0, np.where(x >= k2, 1.0, 1.0 - elementwise_power(inner, k3)))

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        """P = (I − C)(I − B C)⁻¹ F by forward substitution on what enters each class.

        Of the mass g_j entering class j (feed + fragments of coarser classes), the share
        q_j = C_j L_j / (1 − C_j + C_j L_j) leaves it broken, L_j = Σ_{i>j} B_ij = 1 − B_jj summed from
        its small terms, and is spread over the finer classes as B_ij / L_j; the rest, (1 − q_j) g_j
        = (1 − C_j) g_j / (1 − B_jj C_j), is product. This is Whiten's solution with the recirculation
        1/(1 − B_jj C_j) never formed, so a crusher that breaks little out of a class (small t10)
        keeps mass to round-off instead of cancelling large numbers.

        On a batch the substitution runs over the classes j with (...)-shaped vectors; C is
        (..., n) and B (..., n, n) (one B for all rows when t10 and the t-family scale are scalars).
        """
        feed = checked_feed(grid, retained, self)
        c = self.classification(grid.representative_m)
        c[..., -1] = 0.0
        shape = np.broadcast_shapes(np.shape(self.t10_pct), np.shape(self.ore.t_family.scale))
        t10 = np.broadcast_to(np.asarray(self.t10_pct, dtype=float)[..., None], (*shape, grid.n))
        matrix = appearance_matrix(grid, t10, self.ore.t_family, convention=self.appearance)
        finer = np.tril(matrix, -1)
        leaving = finer.sum(axis=-2)  # L_j = 1 − B_jj
        kept = 1.0 - c + c * leaving  # 1 − B_jj C_j
        if np.any(kept <= 0.0):
            index = first_index(kept <= 0.0)
            j, row = index[-1], index[:-1]
            t10_value = float(np.broadcast_to(np.asarray(self.t10_pct), kept.shape[:-1])[row])
            raise ValueError(
                f"{label(self)}: t10_pct {t10_value!r} breaks nothing out of class {j} "
                f"({grid.representative_m[j]!r} m), the crusher cannot discharge it{at_index(row)}"
            )
        broken = c * leaving / kept
        per_parent = leaving[..., None, :]
        spread = np.divide(finer, per_parent, out=np.zeros_like(finer), where=per_parent > 0.0)
        # class-major: entering[j] is the (...)-shaped vector of what enters class j in every row
        entering = np.moveaxis(feed, -1, 0).copy()
        broken_by_class = np.moveaxis(broken, -1, 0)
        spread_by_class = np.moveaxis(spread, (-2, -1), (0, 1))  # (n, n, *P), P broadcasting to (...)
        pad = (1,) * (feed.ndim - spread.ndim + 1)
        spread_by_class = spread_by_class.reshape(grid.n, grid.n, *pad, *spread_by_class.shape[2:])
        product = np.zeros(entering.shape)
        for j in range(grid.n):
            out = broken_by_class[j] * entering[j]
            product[j] = entering[j] - out
            entering[j + 1 :] += out * spread_by_class[j + 1 :, j]
        return conserve_mass(
            np.ascontiguousarray(np.moveaxis(product, 0, -1)), feed.sum(axis=-1), label(self)
        )


__all__ = [
    "Crusher",
    "Device",
    "Grizzly",
    "Screen",
    "device_names",
]
