"""Batches of parameter sets: array parameters laid out against the arrays they are applied to.

A parameter (the ore's A, b and t-family scale, a device's numeric fields) may be a NumPy array, one
value per sampled parameter set, broadcasting to the leading shape ``(...)`` of the ``(..., n)``
arrays processed. These helpers lay such arrays out so that every element of a batch gets the same
numbers, bit for bit, as a call with that element's scalar parameters; the breakage models
(:mod:`cavefrag.comminution.t_family`, :mod:`cavefrag.comminution.appearance`,
:mod:`cavefrag.comminution.breakage`) and the circuit devices (:mod:`cavefrag.comminution.devices`)
share them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def broadcasts(shape: tuple[int, ...], lead: tuple[int, ...]) -> bool:
    """Whether an array of ``shape`` broadcasts to ``lead`` (without growing it)."""
    try:
        return np.broadcast_shapes(shape, lead) == lead
    except ValueError:
        return False


def row_values(name: str, values: float | NDArray[np.float64], shape: tuple[int, ...]) -> NDArray[np.float64]:
    """``values`` (a scalar, or an array broadcasting to ``shape[:-1]``) laid out contiguously over
    ``shape``, the same per row: one operand layout whatever the batch, so each element gets the
    same bits as alone."""
    v = np.asarray(values, dtype=float)
    if v.ndim:
        lead = shape[:-1]
        if not broadcasts(v.shape, lead):
            raise ValueError(f"{name} of shape {v.shape} does not broadcast to the leading shape {lead}")
        v = v[..., None]
    return np.broadcast_to(v, shape).copy()  # C order, 0-d kept


def flat_parameter(name: str, value: float | NDArray[np.float64], lead: tuple[int, ...]) -> Any:
    """A scalar ore parameter as it is; an array one broadcast to ``lead`` and flattened like the elements."""
    if not isinstance(value, np.ndarray):
        return value
    if not broadcasts(value.shape, lead):
        raise ValueError(
            f"ore {name} of shape {value.shape} does not broadcast to the leading shape {lead} of the PSDs"
        )
    return np.broadcast_to(value, lead).reshape(-1)


def trailing_axes(value: Any, ndim: int) -> Any:
    """A scalar parameter as it is; an array one with ``ndim`` new trailing axes (for the sizes)."""
    if isinstance(value, np.ndarray):
        return value.reshape(value.shape + (1,) * ndim)
    return value


_FAST_POWERS = ((2.0, np.square), (0.5, np.sqrt), (1.0, np.positive), (-1.0, np.reciprocal))


def elementwise_power(base: NDArray[np.float64], exponent: Any) -> NDArray[np.float64]:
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


def first_index(mask: NDArray[np.bool_]) -> tuple[int, ...]:
    """Index of the first ``True`` of ``mask`` (C order)."""
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(mask)), mask.shape))


def at_index(index: tuple[int, ...]) -> str:
    """`` at index …`` naming a batch element, empty for a scalar (so scalar messages are unchanged)."""
    if not index:
        return ""
    return f" at index {index[0] if len(index) == 1 else index}"


__all__ = [
    "at_index",
    "broadcasts",
    "elementwise_power",
    "first_index",
    "flat_parameter",
    "row_values",
    "trailing_axes",
]
