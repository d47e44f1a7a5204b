"""One validator style for scalar numbers: each check returns the value as ``float`` or raises ``ValueError``.

Messages name the key and the value, in one of three forms:

* not a real number, or no bound given: ``x50_m must be a finite number, got 'a'``;
* one bound (``low`` or ``high``): ``xi must be finite and > 0, got nan``;
* two bounds: ``dimension must be in (0, 3), got 3.0`` (an interval excludes NaN and ±inf anyway).

Python and NumPy real scalars (and 0-d real arrays) are accepted; booleans and strings are refused
(``True`` is an ``int`` in Python, never a measurement). Callers prefix their own context, e.g.
``f"crusher 'jaw': {exc}"``.

:func:`number_or_array` also takes a NumPy array of real numbers (a batch of sampled parameters) and
checks it elementwise; its message names the first offending element and its index:
``b must be finite and > 0, got nan at index 3``.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray


def _real(name: str, value: object) -> float:
    scalar = isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)
    zero_d = isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "fiu"
    if not (scalar or zero_d):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)  # type: ignore[arg-type]


def _fmt(bound: float) -> str:
    return f"{bound:g}"


class _Bounds(NamedTuple):
    """The optional bounds of a number (``*_open``: that bound excluded)."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def hold(self, v: float | NDArray[np.float64]) -> bool | NDArray[np.bool_]:
        """Whether ``v`` is finite and within the bounds (an array: elementwise)."""
        ok = np.isfinite(v) if isinstance(v, np.ndarray) else math.isfinite(v)
        if self.low is not None:
            ok &= v > self.low if self.low_open else v >= self.low
        if self.high is not None:
            ok &= v < self.high if self.high_open else v <= self.high
        return ok

    def __str__(self) -> str:
        """The condition as the messages write it (``in (0, 3]``, ``finite and > 0``, ...)."""
        low, high = self.low, self.high
        if low is not None and high is not None:
            opening, closing = "(" if self.low_open else "[", ")" if self.high_open else "]"
            return f"in {opening}{_fmt(low)}, {_fmt(high)}{closing}"
        if low is not None:
            return f"finite and {'>' if self.low_open else '≥'} {_fmt(low)}"
        if high is not None:
            return f"finite and {'<' if self.high_open else '≤'} {_fmt(high)}"
        return "a finite number"


def number(
    name: str,
    value: object,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a finite float within the optional bounds (``*_open``: bound excluded)."""
    bounds = _Bounds(low, high, low_open, high_open)
    v = _real(name, value)
    if bounds.hold(v):
        return v
    raise ValueError(f"{name} must be {bounds}, got {value!r}")


def number_or_array(name: str, value: object, **bounds: Any) -> float | NDArray[np.float64]:
    """:func:`number` for a scalar; a NumPy array (ndim ≥ 1, real dtype) is checked elementwise.

    ``bounds``: the keywords of :func:`number` (``low``, ``high``, ``low_open``, ``high_open``). An
    array comes back as a read-only float64 copy; the message names the first offending element
    (C order) and its index. Lists are refused like any other non-number (a config value is a scalar).
    """
    limits = _Bounds(**bounds)  # an unknown keyword is a TypeError, for arrays as for scalars
    if not (isinstance(value, np.ndarray) and value.ndim >= 1):
        return number(name, value, **bounds)
    if value.dtype.kind not in "fiu":
        raise ValueError(f"{name} must be a finite number or an array of them, got dtype {value.dtype}")
    v = np.array(value, dtype=float)
    ok = limits.hold(v)
    if not np.all(ok):
        index = tuple(int(i) for i in np.unravel_index(int(np.argmin(ok)), v.shape))
        where = index[0] if len(index) == 1 else index
        raise ValueError(f"{name} must be {limits}, got {float(v[index])!r} at index {where}")
    v.setflags(write=False)
    return v


def finite(name: str, value: object) -> float:
    """A finite real number."""
    return number(name, value)


def positive(name: str, value: object) -> float:
    """A finite number > 0."""
    return number(name, value, low=0.0, low_open=True)


def non_negative(name: str, value: object) -> float:
    """A finite number ≥ 0."""
    return number(name, value, low=0.0)


def in_range(
    name: str, value: object, low: float, high: float, *, low_open: bool = False, high_open: bool = False
) -> float:
    """A number in ``[low, high]``; ``low_open``/``high_open`` exclude that end."""
    return number(name, value, low=low, high=high, low_open=low_open, high_open=high_open)


__all__ = ["finite", "in_range", "non_negative", "number", "number_or_array", "positive"]
