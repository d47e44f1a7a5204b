"""Handling-circuit devices between drawpoint and SAG-mill feed (the flowsheet is in ``circuit``).

Every device maps PSDs (retained mass fractions on a :class:`~cavefrag.comminution.psd.SizeGrid`, shape
``(..., n)``: one PSD or a batch of them) to PSDs with the same mass, row by row:
``apply(grid, retained) -> retained``. Models, after Napier-Munn et al. (1996):

* :class:`Screen` (also the grizzly): Whiten efficiency curve with bypass, optional devices on the
  oversize (e.g. a rock breaker) before it rejoins the undersize.
* :class:`Crusher`: Whiten (1972, 1974) / Andersen classification-breakage crusher model.
* :class:`TransferPoint`, :class:`OreBin`, :class:`Stockpile`: drops broken by JK impact breakage at
  E = g·H (:func:`cavefrag.comminution.breakage.impact_breakage`).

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

import dataclasses
import functools
import numbers
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.breakage import OreBreakage, appearance_matrix, check_convention, impact_breakage
from cavefrag.comminution.energy import impact_specific_energy
from cavefrag.comminution.psd import SizeGrid, check_psd
from cavefrag.core import checks

MASS_TOLERANCE = 1e-12
"""Largest mass a device may lose or gain (per unit feed mass) before it is an error."""


class Device(Protocol):
    """A handling-circuit device: a name and a mass-conserving PSD → PSD map on (..., n) arrays."""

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
        _check_name(self)
        _number(self, "d50c_m", low=0.0, low_open=True)
        _number(self, "alpha", low=0.0, low_open=True)
        _number(self, "bypass", low=0.0, high=1.0, high_open=True)
        devices = self.oversize
        if not isinstance(devices, (list, tuple)) or not all(_is_device(d) for d in devices):
            raise ValueError(f"{_label(self)}: oversize must be a sequence of devices, got {devices!r}")
        object.__setattr__(self, "oversize", tuple(devices))

    def efficiency(self, size_m: ArrayLike) -> NDArray[np.float64]:
        """Fraction to oversize at ``size_m``; overflow-safe (divided through by e^{αx}).

        With array parameters (shape P) the sizes run along new trailing axes: shape (*P, *size.shape).
        """
        size = np.asarray(size_m, dtype=float)
        d50c, a, bypass = (_trailing(v, size.ndim) for v in (self.d50c_m, self.alpha, self.bypass))
        x = size / d50c
        with np.errstate(over="ignore"):  # e^{α(1−x)} → ∞ for fines: Whiten term → 0
            whiten = -np.expm1(-a * x) / (np.expm1(a * (1.0 - x)) - 2.0 * np.expm1(-a * x))
        return np.clip(bypass + (1.0 - bypass) * whiten, 0.0, 1.0)

    def split(self, grid: SizeGrid, retained: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Mass-weighted (unnormalised) ``(undersize, oversize)`` per row; they add up to the feed."""
        feed = _feed(grid, retained, self)
        over = self.efficiency(grid.representative_m) * feed
        return feed - over, over

    def apply(self, grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
        """Undersize plus the oversize after the ``oversize`` devices.

        Each row's oversize is renormalised to unit mass for the oversize devices and scaled back;
        rows with no oversize mass skip them (only the other rows, with their parameters, are
        passed on).
        """
        feed = _feed(grid, retained, self)
        under, over = self.split(grid, feed)
        if self.oversize:
            over = self._through_oversize(grid, over)
        return conserve_mass(under + over, feed.sum(axis=-1), _label(self))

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
            stream = _rows(device, lead, rows).apply(grid, stream)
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
        _check_breaking_device(self, "crushers")
        _number(self, "k1_m", low=0.0, low_open=True)
        _number(self, "k2_m", low=0.0, low_open=True)
        _number(self, "k3", low=0.0, low_open=True)
        _number(self, "t10_pct", low=0.0, high=100.0, low_open=True)
        try:
            k1, k2 = np.broadcast_arrays(np.asarray(self.k1_m), np.asarray(self.k2_m))
        except ValueError:
            shapes = f"k1_m {np.shape(self.k1_m)} and k2_m {np.shape(self.k2_m)}"
            raise ValueError(f"{_label(self)}: {shapes} do not broadcast together") from None
        if np.any(k1 >= k2):
            index = _first(k1 >= k2)
            low, high = float(k1[index]), float(k2[index])
            raise ValueError(
                f"{_label(self)}: k1_m ({low!r}) must be smaller than k2_m ({high!r}){_at(index)}"
            )

    def classification(self, size_m: ArrayLike) -> NDArray[np.float64]:
        """Probability C(x) that a particle of size ``size_m`` is selected for breakage.

        (K2 − x) is clipped into [0, K2 − K1] before the division, so K1 ≈ K2 (a sharp classifier,
        even with a subnormal K2 − K1) neither overflows nor leaves [0, 1]. With array parameters
        (shape P) the sizes run along new trailing axes: shape (*P, *size.shape).
        """
        x = np.asarray(size_m, dtype=float)
        k1, k2, k3 = (_trailing(v, x.ndim) for v in (self.k1_m, self.k2_m, self.k3))
        span = k2 - k1  # > 0: k1_m < k2_m is checked on construction
        inner = np.clip(k2 - x, 0.0, span) / span
        return np.where(x <= k1, 0.0, np.where(x >= k2, 1.0, 1.0 - _power(inner, k3)))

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
        feed = _feed(grid, retained, self)
        c = self.classification(grid.representative_m)
        c[..., -1] = 0.0
        shape = np.broadcast_shapes(np.shape(self.t10_pct), np.shape(self.ore.t_family.scale))
        t10 = np.broadcast_to(np.asarray(self.t10_pct, dtype=float)[..., None], (*shape, grid.n))
        matrix = appearance_matrix(grid, t10, self.ore.t_family, convention=self.appearance)
        finer = np.tril(matrix, -1)
        leaving = finer.sum(axis=-2)  # L_j = 1 − B_jj
        kept = 1.0 - c + c * leaving  # 1 − B_jj C_j
        if np.any(kept <= 0.0):
            index = _first(kept <= 0.0)
            j, row = index[-1], index[:-1]
            t10_value = float(np.broadcast_to(np.asarray(self.t10_pct), kept.shape[:-1])[row])
            raise ValueError(
                f"{_label(self)}: t10_pct {t10_value!r} breaks nothing out of class {j} "
                f"({grid.representative_m[j]!r} m), the crusher cannot discharge it{_at(row)}"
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
            np.ascontiguousarray(np.moveaxis(product, 0, -1)), feed.sum(axis=-1), _label(self)
        )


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
    what went in. The drop uses ``appearance`` (default: the ore's ``appearance.low_energy``);
    ``drop_height_m`` may be an array broadcasting to the feed's leading shape.
    """

    kind: ClassVar[str] = "storage"
    name: str
    ore: OreBreakage = field(repr=False, compare=False)
    drop_height_m: float | NDArray[np.float64] = 0.0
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
    out = conserve_mass(psd, feed.sum(axis=-1), _label(device))
    if isinstance(height_m, np.ndarray):  # as the scalar path: no drop, no change (not even round-off)
        out = np.where(np.broadcast_to(height_m == 0.0, feed.shape[:-1])[..., None], feed, out)
    return out


def _feed(grid: SizeGrid, retained: ArrayLike, device: Any) -> NDArray[np.float64]:
    """The device's feed checked as PSDs (..., n); its array parameters must broadcast to (...)."""
    psd = check_psd(retained, f"{_label(device)} feed")
    if psd.shape[-1:] != (grid.n,):
        raise ValueError(
            f"{_label(device)}: feed must be PSDs with {grid.n} classes on the last axis, "
            f"got shape {psd.shape}"
        )
    _check_lead(device, psd.shape[:-1])
    return np.ascontiguousarray(psd)  # rows contiguous: each row's sums as for that row alone


def conserve_mass(psd: ArrayLike, mass: ArrayLike, label: str) -> NDArray[np.float64]:
    """Check every row of ``psd`` (..., n) keeps its ``mass`` (a number or one per row) to
    ``MASS_TOLERANCE``; clip round-off negatives, renormalise the rows that are off."""
    out = np.ascontiguousarray(psd, dtype=float)  # each row summed as that row alone
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{label}: output contains non-finite values")
    if np.any(out < -MASS_TOLERANCE):
        raise ValueError(f"{label}: output has a negative mass fraction ({float(out.min())!r})")
    out = np.maximum(out, 0.0)
    total = out.sum(axis=-1)
    mass_in = np.asarray(mass, dtype=float)
    if not np.all(np.abs(total - mass_in) <= MASS_TOLERANCE):
        mass_in, total = np.broadcast_arrays(mass_in, total)
        row = _first(~(np.abs(total - mass_in) <= MASS_TOLERANCE))
        raise ValueError(
            f"{label} does not conserve mass: {float(mass_in[row])!r} in, {float(total[row])!r} out{_at(row)}"
        )
    differs = total != mass_in
    if np.any(differs):
        ratio = np.divide(mass_in, total, out=np.ones(differs.shape), where=differs)
        out = np.where(differs[..., None], out * ratio[..., None], out)
    return check_psd(out, f"{label} output")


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
    """Check the numeric field ``key`` of ``device`` (:func:`cavefrag.core.checks.number_or_array`, an array
    elementwise); store it as a float or a read-only float array."""
    try:
        value = checks.number_or_array(key, getattr(device, key), **bounds)
    except ValueError as exc:
        raise ValueError(f"{_label(device)}: {exc}") from None
    object.__setattr__(device, key, value)


def _trailing(value: Any, ndim: int) -> Any:
    """A scalar parameter as it is; an array one with ``ndim`` new trailing axes (for the sizes)."""
    if isinstance(value, np.ndarray):
        return value.reshape(value.shape + (1,) * ndim)
    return value


_FAST_POWERS = ((2.0, np.square), (0.5, np.sqrt), (1.0, np.positive), (-1.0, np.reciprocal))


def _power(base: NDArray[np.float64], exponent: Any) -> NDArray[np.float64]:
    """``base ** exponent``; with an array exponent each element gets the bits a scalar exponent gives.

    NumPy computes ``array ** s`` for s = 2, 0.5, 1, −1 by square, sqrt, copy and reciprocal rather than
    pow, which can differ in the last bit: those exponents are done the same way elementwise.
    """
    if not isinstance(exponent, np.ndarray):
        return base**exponent
    exponent = np.broadcast_to(exponent, np.broadcast_shapes(base.shape, exponent.shape))
    out = np.power(base, exponent)
    for special, op in _FAST_POWERS:
        hit = exponent == special
        if np.any(hit):
            out = np.where(hit, op(base), out)
    return out


def _first(mask: NDArray[np.bool_]) -> tuple[int, ...]:
    """Index of the first ``True`` of ``mask`` (C order)."""
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(mask)), mask.shape))


def _at(index: tuple[int, ...]) -> str:
    """`` at index …`` naming a batch element, empty for a scalar (so scalar messages are unchanged)."""
    if not index:
        return ""
    return f" at index {index[0] if len(index) == 1 else index}"


def _broadcasts(shape: tuple[int, ...], lead: tuple[int, ...]) -> bool:
    try:
        return np.broadcast_shapes(shape, lead) == lead
    except ValueError:
        return False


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


def _check_lead(device: Any, lead: tuple[int, ...]) -> None:
    """Every array parameter of ``device`` (and of its oversize devices) broadcasts to ``lead``."""
    for key, value in _array_parameters(device):
        if not _broadcasts(value.shape, lead):
            raise ValueError(
                f"{_label(device)}: {key} has shape {value.shape}, which does not broadcast to "
                f"the feed's leading shape {lead}"
            )
    for inner in getattr(device, "oversize", ()):
        _check_lead(inner, lead)


def _rows(device: Any, lead: tuple[int, ...], rows: NDArray[np.intp]) -> Any:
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
            inner = tuple(_rows(d, lead, rows) for d in value)
            if any(a is not b for a, b in zip(inner, value, strict=True)):
                changes[f.name] = inner
    return dataclasses.replace(device, **changes) if changes else device  # type: ignore[type-var]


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
