"""One validator style for scalar numbers: each check returns the value as ``float`` or raises ``ValueError``.

Messages name the key and the value, in one of three forms:

* not a real number, or no bound given: ``x50_m must be a finite number, got 'a'``;
* one bound (``low`` or ``high``): ``xi must be finite and > 0, got nan``;
* two bounds: ``dimension must be in (0, 3), got 3.0`` (an interval excludes NaN and ±inf anyway).

Python and NumPy real scalars (and 0-d real arrays) are accepted; booleans and strings are refused
(``True`` is an ``int`` in Python, never a measurement). Callers prefix their own context, e.g.
``f"crusher 'jaw': {exc}"``.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def _real(name: str, value: object) -> float:
    scalar = isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)
    zero_d = isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "fiu"
    if not (scalar or zero_d):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)  # type: ignore[arg-type]


def _fmt(bound: float) -> str:
    return f"{bound:g}"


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
    v = _real(name, value)
    too_low = low is not None and not (v > low if low_open else v >= low)
    too_high = high is not None and not (v < high if high_open else v <= high)
    if math.isfinite(v) and not too_low and not too_high:
        return v
    if low is not None and high is not None:
        cond = f"in {'(' if low_open else '['}{_fmt(low)}, {_fmt(high)}{')' if high_open else ']'}"
    elif low is not None:
        cond = f"finite and {'>' if low_open else '≥'} {_fmt(low)}"
    elif high is not None:
        cond = f"finite and {'<' if high_open else '≤'} {_fmt(high)}"
    else:
        cond = "a finite number"
    raise ValueError(f"{name} must be {cond}, got {value!r}")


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


__all__ = ["finite", "in_range", "non_negative", "number", "positive"]
