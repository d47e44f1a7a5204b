"""Print only the digits a result has: a figure rounded to the first significant digit of its error."""

from __future__ import annotations

import math


def significant(error: float) -> float:
    """An error to its first significant digit (two when that digit is 1); NaN and 0 unchanged."""
    if not math.isfinite(error) or error <= 0.0:
        return error
    return round(error, decimals_of(error))


def honest_round(value: float, error: float) -> float:
    """``value`` rounded to the decimal of its error's first significant digit (two when it is 1);
    unchanged when the error is 0 or not finite."""
    if not math.isfinite(value) or not math.isfinite(error) or error <= 0.0:
        return value
    return round(value, decimals_of(error)) + 0.0  # + 0.0: no "-0.0" from a round-off below zero


def decimals_of(error: float) -> int:
    """Decimals that keep the first significant digit of ``error`` (two digits when it starts with 1)."""
    exponent = math.floor(math.log10(error))
    leading = error / 10.0**exponent
    digits = 2 if round(leading, 6) < 2.0 else 1
    return digits - 1 - exponent
