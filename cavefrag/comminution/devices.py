"""Handling-circuit devices between drawpoint and SAG-mill feed (the flowsheet is in ``circuit``).

Every device maps one 1-D PSD (retained mass fractions on a :class:`~cavefrag.comminution.psd.SizeGrid`) to
another with the same mass: ``apply(grid, retained) -> retained``. Models, after Napier-Munn et al.
(1996):

* :class:`Screen` (also the grizzly): Whiten efficiency curve with bypass, optional devices on the
  oversize (e.g. a rock breaker) before it rejoins the undersize.
* :class:`Crusher`: Whiten (1972, 1974) / Andersen classification-breakage crusher model.
* :class:`TransferPoint`, :class:`OreBin`, :class:`Stockpile`: drops broken by JK impact breakage at
  E = g·H (:func:`cavefrag.comminution.breakage.impact_breakage`).

Each breaking device has an ``appearance`` convention (``t1_knot`` or ``no_t1_knot``,
docs/t_family_conventions.md); left ``None`` it takes the ore's ``appearance.crushers`` (crusher)
or ``appearance.low_energy`` (drops).

References: Whiten, W. J. (1972) The simulation of crushing plants with models developed using
multiple spline regression, J. S. Afr. Inst. Min. Metall. 72, 257–264. Whiten, W. J. (1974) A matrix
theory of comminution machines, Chem. Eng. Sci. 29, 589–599. Napier-Munn, T. J., Morrell, S.,
Morrison, R. D., Kojovic, T. (1996) Mineral Comminution Circuits: Their Operation and Optimisation,
JKMRC Monograph Series, Brisbane.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag import checks
from cavefrag.comminution.breakage import OreBreakage, appearance_matrix, check_convention, impact_breakage
from cavefrag.comminution.energy import impact_specific_energy
from cavefrag.comminution.psd import SizeGrid, check_psd

MASS_TOLERANCE = 1e-12
"""Largest mass a device may lose or gain (per unit feed mass) before it is an error."""


class Device(Protocol):
    """A handling-circuit device: a name and a mass-conserving PSD → PSD map."""

    @property
    def name(self) -> str: ...

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]: ...


# ---------------------------------------------------------------------------------------------
# devices


@dataclass(frozen=True, kw_only=True)
class Screen:
    """Screen or grizzly with Whiten's efficiency curve plus bypass (Napier-Munn et al. 1996).

    Fraction of class i reporting to oversize, x = d_i/d50c with d_i the representative size:
    E(x) = bypass + (1 − bypass)·(e^{αx} − 1)/(e^{αx} + e^{α} − 2), so E → bypass for fines,
    E → 1 for coarse and E(1) = (1 + bypass)/2. ``bypass`` is the fraction of fines misplaced to
    oversize. The renormalised oversize passes through ``oversize`` devices in order (e.g. a rock
    breaker) and rejoins the undersize; with none, :meth:`apply` returns the feed.
    """

    kind: ClassVar[str] = "screen"
    name: str
    d50c_m: float
    alpha: float
    bypass: float = 0.0
    oversize: tuple[Device, ...] = ()

    def __post_init__(self) -> None:
        _check_name(self)
        _number(self, "d50c_m", low=0.0, low_open=True)
        _number(self, "alpha", low=0.0, low_open=True)
        _number(self, "bypass", low=0.0, high=1.0, high_open=True)
        devices = self.oversize
        if not isinstance(devices, (list, tuple)) or not all(_is_device(d) for d in devices):
            raise ValueError(f"{_label(self)}: oversize must be a sequence of devices, got {devices!r}")
        object.__setattr__(self, "oversize", tuple(devices))

    def efficiency(self, size_m: ArrayLike) -> NDArray[np.float64]:
        """Fraction to oversize at ``size_m``; overflow-safe (divided through by e^{αx})."""
        a, x = self.alpha, np.asarray(size_m, dtype=float) / self.d50c_m
        with np.errstate(over="ignore"):  # e^{α(1−x)} → ∞ for fines: Whiten term → 0
            whiten = -np.expm1(-a * x) / (np.expm1(a * (1.0 - x)) - 2.0 * np.expm1(-a * x))
        return np.clip(self.bypass + (1.0 - self.bypass) * whiten, 0.0, 1.0)

    def split(self, grid: SizeGrid, retained: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Mass-weighted (unnormalised) ``(undersize, oversize)``; they add up to the feed."""
        feed = _feed(grid, retained, self)
        over = self.efficiency(grid.representative_m) * feed
        return feed - over, over

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        """Undersize plus the oversize after the ``oversize`` devices."""
        feed = _feed(grid, retained, self)
        under, over = self.split(grid, feed)
        mass = float(over.sum())
        if mass > 0.0 and self.oversize:
            stream = over / mass
            for device in self.oversize:
                stream = device.apply(grid, stream)
            over = mass * stream
        return conserve_mass(under + over, float(feed.sum()), _label(self))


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
    sharp classifier limit.
    """

    kind: ClassVar[str] = "crusher"
    name: str
    ore: OreBreakage = field(repr=False, compare=False)
    k1_m: float
    k2_m: float
    t10_pct: float
    k3: float = 2.3
    appearance: str | None = None

    def __post_init__(self) -> None:
        _check_breaking_device(self, "crushers")
        _number(self, "k1_m", low=0.0, low_open=True)
        _number(self, "k2_m", low=0.0, low_open=True)
        _number(self, "k3", low=0.0, low_open=True)
        _number(self, "t10_pct", low=0.0, high=100.0, low_open=True)
        if self.k1_m >= self.k2_m:
            raise ValueError(
                f"{_label(self)}: k1_m ({self.k1_m!r}) must be smaller than k2_m ({self.k2_m!r})"
            )

    def classification(self, size_m: ArrayLike) -> NDArray[np.float64]:
        """Probability C(x) that a particle of size ``size_m`` is selected for breakage.

        (K2 − x) is clipped into [0, K2 − K1] before the division, so K1 ≈ K2 (a sharp classifier,
        even with a subnormal K2 − K1) neither overflows nor leaves [0, 1].
        """
        x = np.asarray(size_m, dtype=float)
        span = self.k2_m - self.k1_m  # > 0: k1_m < k2_m is checked on construction
        inner = np.clip(self.k2_m - x, 0.0, span) / span
        return np.where(x <= self.k1_m, 0.0, np.where(x >= self.k2_m, 1.0, 1.0 - inner**self.k3))

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        """P = (I − C)(I − B C)⁻¹ F by forward substitution on what enters each class.

        Of the mass g_j entering class j (feed + fragments of coarser classes), the share
        q_j = C_j L_j / (1 − C_j + C_j L_j) leaves it broken, L_j = Σ_{i>j} B_ij = 1 − B_jj summed from
        its small terms, and is spread over the finer classes as B_ij / L_j; the rest, (1 − q_j) g_j
        = (1 − C_j) g_j / (1 − B_jj C_j), is product. This is Whiten's solution with the recirculation
        1/(1 − B_jj C_j) never formed, so a crusher that breaks little out of a class (small t10)
        keeps mass to round-off instead of cancelling large numbers.
        """
        feed = _feed(grid, retained, self)
        c = self.classification(grid.representative_m)
        c[-1] = 0.0
        t10 = np.full(grid.n, self.t10_pct)
        finer = np.tril(appearance_matrix(grid, t10, self.ore.t_family, convention=self.appearance), -1)
        leaving = finer.sum(axis=0)  # L_j = 1 − B_jj
        kept = 1.0 - c + c * leaving  # 1 − B_jj C_j
        if np.any(kept <= 0.0):
            j = int(np.argmax(kept <= 0.0))
            raise ValueError(
                f"{_label(self)}: t10_pct {self.t10_pct!r} breaks nothing out of class {j} "
                f"({grid.representative_m[j]!r} m), the crusher cannot discharge it"
            )
        broken = c * leaving / kept
        spread = np.divide(finer, leaving, out=np.zeros_like(finer), where=leaving > 0.0)
        entering = feed.copy()
        product = np.zeros(grid.n)
        for j in range(grid.n):
            out = broken[j] * entering[j]
            product[j] = entering[j] - out
            entering[j + 1 :] += out * spread[j + 1 :, j]
        return conserve_mass(product, float(feed.sum()), _label(self))


@dataclass(frozen=True, kw_only=True)
class TransferPoint:
    """Conveyor transfer or chute: ``count`` identical drops of ``drop_height_m`` in series.

    Each drop breaks the stream once by impact at E = g·H (J/kg) with the ore's t10(E), under
    ``appearance`` (default: the ore's ``appearance.low_energy``).
    """

    kind: ClassVar[str] = "transfer"
    name: str
    ore: OreBreakage = field(repr=False, compare=False)
    drop_height_m: float
    count: int = 1
    appearance: str | None = None

    def __post_init__(self) -> None:
        _check_breaking_device(self, "low_energy")
        _number(self, "drop_height_m", low=0.0)
        if isinstance(self.count, bool) or not isinstance(self.count, numbers.Integral):
            raise ValueError(f"{_label(self)}: count must be an integer ≥ 1, got {self.count!r}")
        if self.count < 1:
            raise ValueError(f"{_label(self)}: count must be ≥ 1, got {self.count!r}")
        object.__setattr__(self, "count", int(self.count))

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        return _drops(grid, _feed(grid, retained, self), self, self.drop_height_m, self.count)


@dataclass(frozen=True, kw_only=True)
class _Storage:
    """Pass-through store, broken once on filling by a fall of ``drop_height_m`` (0: unchanged).

    Segregation is not modelled: at steady state the discharge is the mass-weighted blend of
    what went in. The drop uses ``appearance`` (default: the ore's ``appearance.low_energy``).
    """

    kind: ClassVar[str] = "storage"
    name: str
    ore: OreBreakage = field(repr=False, compare=False)
    drop_height_m: float = 0.0
    appearance: str | None = None

    def __post_init__(self) -> None:
        _check_breaking_device(self, "low_energy")
        _number(self, "drop_height_m", low=0.0)

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        return _drops(grid, _feed(grid, retained, self), self, self.drop_height_m, 1)


@dataclass(frozen=True, kw_only=True)
class OreBin(_Storage):
    """Ore bin (surge bin): pass-through with an optional filling drop; segregation not modelled."""

    kind: ClassVar[str] = "bin"


@dataclass(frozen=True, kw_only=True)
class Stockpile(_Storage):
    """Stockpile: pass-through with an optional filling drop; segregation not modelled."""

    kind: ClassVar[str] = "stockpile"


# ---------------------------------------------------------------------------------------------
# helpers


def _drops(
    grid: SizeGrid, feed: NDArray[np.float64], device: Any, height_m: float, count: int
) -> NDArray[np.float64]:
    if height_m == 0.0:
        return feed.copy()
    energy = impact_specific_energy(height_m)
    psd = feed
    for _ in range(count):
        psd = impact_breakage(grid, psd, energy, device.ore, convention=device.appearance)
    return conserve_mass(psd, float(feed.sum()), _label(device))


def _feed(grid: SizeGrid, retained: ArrayLike, device: Any) -> NDArray[np.float64]:
    psd = check_psd(retained, f"{_label(device)} feed")
    if psd.shape != (grid.n,):
        raise ValueError(
            f"{_label(device)}: feed must be a 1-D PSD with {grid.n} classes, got shape {psd.shape}"
        )
    return psd


def conserve_mass(psd: ArrayLike, mass: float, label: str) -> NDArray[np.float64]:
    """Check ``psd`` keeps ``mass`` to ``MASS_TOLERANCE``; clip round-off negatives, renormalise."""
    out = np.asarray(psd, dtype=float)
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{label}: output contains non-finite values")
    if np.any(out < -MASS_TOLERANCE):
        raise ValueError(f"{label}: output has a negative mass fraction ({float(out.min())!r})")
    out = np.maximum(out, 0.0)
    total = float(out.sum())
    if not abs(total - mass) <= MASS_TOLERANCE:
        raise ValueError(f"{label} does not conserve mass: {mass!r} in, {total!r} out")
    return check_psd(out * (mass / total) if total != mass else out, f"{label} output")


def device_names(devices: Sequence[Device]) -> Iterator[str]:
    for device in devices:
        yield device.name
        yield from device_names(getattr(device, "oversize", ()))


def _label(device: Any) -> str:
    return f"{getattr(device, 'kind', 'device')} {getattr(device, 'name', '?')!r}"


def _check_name(device: Any) -> None:
    if not isinstance(device.name, str) or not device.name:
        raise ValueError(f"{device.kind} name must be a non-empty string, got {device.name!r}")


def _check_ore(device: Any) -> None:
    if not isinstance(device.ore, OreBreakage):
        raise ValueError(f"{_label(device)}: ore must be an OreBreakage, got {device.ore!r}")


def _check_breaking_device(device: Any, event: str) -> None:
    """Name and ore of a device that breaks rock, and its appearance convention resolved: ``None``
    takes the ore's choice for the ``event`` kind (``"crushers"`` or ``"low_energy"``)."""
    _check_name(device)
    _check_ore(device)
    default = getattr(device.ore.appearance, event)
    name = default if device.appearance is None else device.appearance
    try:
        object.__setattr__(device, "appearance", check_convention(name))
    except ValueError as exc:
        raise ValueError(f"{_label(device)}: {exc}") from None


def _is_device(obj: Any) -> bool:
    return isinstance(getattr(obj, "name", None), str) and callable(getattr(obj, "apply", None))


def _number(device: Any, key: str, **bounds: Any) -> None:
    """Check the numeric field ``key`` of ``device`` (:func:`cavefrag.checks.number`); store it as float."""
    try:
        value = checks.number(key, getattr(device, key), **bounds)
    except ValueError as exc:
        raise ValueError(f"{_label(device)}: {exc}") from None
    object.__setattr__(device, key, value)


__all__ = [
    "MASS_TOLERANCE",
    "Crusher",
    "Device",
    "Grizzly",
    "OreBin",
    "Screen",
    "Stockpile",
    "TransferPoint",
]
