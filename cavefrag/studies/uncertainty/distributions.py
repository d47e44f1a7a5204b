"""The distributions of the uncertain inputs: a key's allowed range, a distribution resolved to numbers
(its inverse CDF), one built from its config spec, and the back-analysis posterior.

A distribution may only put mass inside the schema's range for its key: a uniform or triangular must
lie inside it; a normal or lognormal is truncated at its ``low``/``high`` or, without them, at the
range itself, and is refused when that would cut off more than :data:`MASS_OUTSIDE_TOLERANCE` of it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from cavefrag.core.errors import key_value
from cavefrag.studies.uncertainty.input_keys import DERIVED_XI, XI_KEY

MASS_OUTSIDE_TOLERANCE = 1e-6
"""Largest probability a normal or lognormal without ``low``/``high`` may put outside its key's range
(it is then truncated at the range); more is refused."""


@dataclass(frozen=True)
class Range:
    """An allowed interval of a key (from the schema): ``low``/``high`` with open or closed ends."""

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False

    def holds(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return bool(above and below)

    def text(self) -> str:
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}{')' if self.high_open else ']'}"


@dataclass(frozen=True)
class Distribution:
    """One input's distribution, resolved to numbers: ``kind`` with ``low``/``high`` (support or
    truncation, ±inf for none) and ``centre``/``spread`` (normal: mean, sd; lognormal: median,
    log_sd; triangular: mode; uniform: unused)."""

    kind: str
    low: float
    high: float
    centre: float = math.nan
    spread: float = 0.0
    log_edges: tuple[float, ...] = ()
    """``posterior`` only: cell edges in ln value, with ``cdf`` the cumulative mass at each edge."""
    cdf: tuple[float, ...] = ()

    @property
    def is_point(self) -> bool:
        if self.kind == "posterior":
            return False
        if self.kind in ("uniform", "triangular"):
            return self.low == self.high
        return self.spread == 0.0

    def support(self) -> tuple[float, float]:
        """Smallest and largest value the distribution can take."""
        if self.is_point:
            value = self.point_value()
            return value, value
        if self.kind == "lognormal":
            return max(self.low, 0.0), self.high
        return self.low, self.high

    def point_value(self) -> float:
        return self.low if self.kind in ("uniform", "triangular") else self.centre

    def ppf(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Inverse CDF at probabilities ``u`` in (0, 1)."""
        u = np.asarray(u, dtype=float)
        if self.is_point:
            return np.full(u.shape, self.point_value())
        if self.kind == "posterior":
            return np.exp(np.interp(u, self.cdf, self.log_edges))
        if self.kind == "uniform":
            return self.low + u * (self.high - self.low)
        if self.kind == "triangular":
            c = (self.centre - self.low) / (self.high - self.low)
            return stats.triang.ppf(u, c, loc=self.low, scale=self.high - self.low)
        if self.kind == "normal":
            a, b = (self.low - self.centre) / self.spread, (self.high - self.centre) / self.spread
            return stats.truncnorm.ppf(u, a, b, loc=self.centre, scale=self.spread)
        # lognormal: ln x is a normal truncated at ln low, ln high
        mu = math.log(self.centre)
        log_low = math.log(self.low) if self.low > 0.0 else -math.inf
        log_high = math.log(self.high) if math.isfinite(self.high) else math.inf
        a, b = (log_low - mu) / self.spread, (log_high - mu) / self.spread
        return np.exp(stats.truncnorm.ppf(u, a, b, loc=mu, scale=self.spread))

    def mass_outside(self, allowed: Range) -> float:
        """Probability of the untruncated normal/lognormal outside ``allowed``."""
        if self.kind == "normal":
            dist = stats.norm(self.centre, self.spread)
            return float(dist.cdf(allowed.low) + dist.sf(allowed.high))
        low = math.log(allowed.low) if allowed.low > 0.0 else -math.inf
        dist = stats.norm(math.log(self.centre), self.spread)
        return float(dist.cdf(low) + dist.sf(math.log(allowed.high)))

    def describe(self) -> str:
        if self.kind == "posterior":
            low, median, high = self.ppf(np.array([0.025, 0.5, 0.975]))
            return f"back-analysis posterior (median {median:.3g}, 95 % {low:.3g}–{high:.3g})"
        if self.kind in ("uniform", "triangular"):
            mode = f", mode {self.centre:g}" if self.kind == "triangular" else ""
            return f"{self.kind}({self.low:g}, {self.high:g}{mode})"
        name = "mean" if self.kind == "normal" else "median"
        spread = "sd" if self.kind == "normal" else "log_sd"
        return f"{self.kind}({name} {self.centre:g}, {spread} {self.spread:g})"


def distribution_from_spec(
    key: str, spec: Mapping[str, Any], nominal: float | None, allowed: Range, derived: Mapping[str, float]
) -> Distribution:
    """The numbers of one input's distribution (derived ξ from ``derived``: ``mean``, ``sd``)."""
    where = f"uncertainty.inputs.{key}"
    kind = spec["distribution"]
    keys = {
        "uniform": ({"low", "high"}, set()),
        "triangular": ({"low", "high"}, {"mode"}),
        "normal": (set(), {"mean", "sd", "relative_sd", "low", "high"}),
        "lognormal": ({"log_sd"}, {"median", "low", "high"}),
        "from_backanalysis": (set(), set()),
        "from_shear_cell": (set(), set()),
    }[kind]
    given = set(spec) - {"distribution"}
    for name in sorted(keys[0] - given):
        raise ValueError(f"{key_value(where, spec)}: {kind} needs '{name}'")
    for name in sorted(given - keys[0] - keys[1]):
        raise ValueError(f"{key_value(f'{where}.{name}', spec[name])}: not a value of a {kind} distribution")
    if kind in DERIVED_XI:
        if key != XI_KEY:
            raise ValueError(f"{key_value(f'{where}.distribution', kind)}: only for {XI_KEY}")
        if not derived:
            raise ValueError(f"{key_value(f'{where}.distribution', kind)}: its result file was not given")
        if "posteriors" in derived:
            return derived["posteriors"][XI_KEY]
        return Distribution("normal", allowed.low, allowed.high, derived["mean"], derived["sd"])

    def centre(name: str) -> float:
        value = spec.get(name, nominal)
        if value is None:
            raise ValueError(f"{key_value(where, spec)}: give '{name}' (the config has no number for {key})")
        return float(value)

    low, high = float(spec.get("low", -math.inf)), float(spec.get("high", math.inf))
    if low > high:
        raise ValueError(f"{key_value(f'{where}.low', low)}: above high = {high!r} (bounds reversed)")
    if kind == "uniform":
        return Distribution("uniform", low, high)
    if kind == "triangular":
        mode = centre("mode")
        if not low <= mode <= high:
            raise ValueError(
                f"{key_value(f'{where}.mode', mode)}: must lie in [low, high] = [{low!r}, {high!r}]"
            )
        return Distribution("triangular", low, high, mode)
    if kind == "normal":
        if "sd" in spec and "relative_sd" in spec:
            raise ValueError(f"{key_value(where, spec)}: give sd or relative_sd, not both")
        mean = centre("mean")
        if "sd" in spec:
            sd = float(spec["sd"])
        elif "relative_sd" in spec:
            sd = abs(mean) * float(spec["relative_sd"])
        else:
            raise ValueError(f"{key_value(where, spec)}: normal needs 'sd' or 'relative_sd'")
        dist = Distribution("normal", low, high, mean, sd)
    else:
        median = centre("median")
        if not median > 0.0:
            raise ValueError(f"{key_value(where, spec)}: a lognormal needs a median > 0, {key} is {median!r}")
        dist = Distribution("lognormal", low, high, median, float(spec["log_sd"]))
    if not dist.is_point and not (dist.low <= dist.centre <= dist.high):
        name = "mean" if kind == "normal" else "median"
        raise ValueError(
            f"{key_value(f'{where}.{name}', dist.centre)}: outside its truncation [{low!r}, {high!r}]"
        )
    return dist


def within_range(key: str, dist: Distribution, allowed: Range) -> Distribution:
    """``dist`` if it puts no mass outside ``allowed`` (an untruncated normal/lognormal is truncated at
    the range when it puts at most :data:`MASS_OUTSIDE_TOLERANCE` outside it), else ValueError."""
    where = f"uncertainty.inputs.{key}"
    if dist.kind in ("normal", "lognormal") and not dist.is_point:
        untruncated = [math.isinf(dist.low), math.isinf(dist.high)]
        if any(untruncated):
            outside = dist.mass_outside(allowed)
            if outside > MASS_OUTSIDE_TOLERANCE:
                raise ValueError(
                    f"{key_value(where, dist.describe())}: puts {outside:.3g} of its mass outside the "
                    f"range {allowed.text()} of {key}; narrow it or give low/high within the range"
                )
            dist = Distribution(
                dist.kind,
                allowed.low if untruncated[0] else dist.low,
                allowed.high if untruncated[1] else dist.high,
                dist.centre,
                dist.spread,
            )
    low, high = dist.support()
    ends_inside = allowed.holds(low) and allowed.holds(high)
    truncated_at_open_end = dist.kind in ("normal", "lognormal") and not dist.is_point
    if truncated_at_open_end:  # a truncation point itself has no mass: an open range end may be one
        ends_inside = allowed.low <= low and high <= allowed.high and low < high
    if not ends_inside:
        raise ValueError(
            f"{key_value(where, dist.describe())}: puts mass outside the range {allowed.text()} of {key} "
            f"(support [{low:g}, {high:g}])"
        )
    return dist


def posterior_distribution(values: Sequence[float], mass: Sequence[float]) -> Distribution:
    """A ``posterior`` distribution from a back-analysis marginal: ``mass`` at positive ``values``
    (ascending), each node's mass spread over its cell in ln value (midpoints, the end cells clipped
    at the end nodes), as :func:`cavefrag.studies.joint_backanalysis.log_quantiles`."""
    logs = np.log(np.asarray(values, dtype=float))
    weights = np.asarray(mass, dtype=float)
    edges = np.concatenate([[logs[0]], 0.5 * (logs[1:] + logs[:-1]), [logs[-1]]])
    cdf = np.concatenate([[0.0], np.cumsum(weights) / weights.sum()])
    return Distribution("posterior", float(np.exp(logs[0])), float(np.exp(logs[-1])),
                        log_edges=tuple(edges.tolist()), cdf=tuple(cdf.tolist()))  # fmt: skip


__all__ = [
    "MASS_OUTSIDE_TOLERANCE",
    "Distribution",
    "Range",
    "distribution_from_spec",
    "posterior_distribution",
    "within_range",
]
