"""Back-analysis of the shear comminution efficiency ξ against measured drawpoint PSDs (paper §4.1).

The paper finds ξ ≈ 5 % by matching predicted to sieved drawpoint PSDs. Here:

* **Misfit.** Least squares on cumulative passing: S(ξ) = Σ_windows Σ_points (P_meas − P_pred(ξ))²,
  P_pred interpolated at the measured sieve sizes linearly in log10(size)
  (:func:`predicted_passing_at`). All points weigh the same (passing is a fraction 0–1).
* **Search.** In log ξ: ``n_scan`` log-spaced points over ``bounds``, then the best scan bracket is
  refined with ``scipy.optimize.minimize_scalar(method='bounded')`` on log ξ.
* **Confidence interval** (profile, one parameter, N points): {ξ : S(ξ) ≤ S_min·(1 + F_c(1, N−1)/(N−1))},
  F_c the ``confidence`` quantile of the F distribution; each end is bracketed by walking the scan
  outward from the optimum to the first point above the threshold, then found with ``brentq``.
  Exact for a predictor linear in log ξ (it is then the t interval); an end that stays below the
  threshold up to a bound is reported as open (``None``) and flagged ``at_bound``.
* **Identifiability.** A misfit flat over the bounds ((S_max − S_min)/max(S_min, tiny) below
  ``flat_tolerance``), an optimum on a bound (the data then give a one-sided limit at best) or an
  interval open at both ends (the misfit stays under the threshold over all the bounds: nearly flat,
  the optimum is noise) gives ``identifiable=False`` and a message; a flat misfit reports no ξ at all.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, stats

from cavefrag.core import checks
from cavefrag.hybrid.measured import MeasuredPSD

FLAT_TOLERANCE = 1e-3
LOG_XTOL = 1e-10
"""Tolerance (in ln ξ) of the refinement and of the interval roots."""

Predictor = Callable[[float], ArrayLike]


def predicted_passing_at(
    grid_sizes_m_upper: ArrayLike, cumulative_passing: ArrayLike, sizes_m: ArrayLike
) -> NDArray[np.float64]:
    """A predicted passing curve (given at the grid's descending sieve sizes) at ``sizes_m``.

    Between the grid's sieves: linear in log10(size). Above the top sieve: 1 (everything passes).
    Below the bottom sieve: linear in size from the bottom sieve's value to 0 at size 0 (the pan
    convention of :mod:`cavefrag.comminution.psd`), never negative, so no log extrapolation can
    run away below the grid.
    """
    up = np.asarray(grid_sizes_m_upper, dtype=float)
    cum = np.asarray(cumulative_passing, dtype=float)
    size = np.asarray(sizes_m, dtype=float)
    if up.ndim != 1 or up.size < 2 or np.any(~np.isfinite(up)) or np.any(up <= 0) or np.any(np.diff(up) >= 0):
        raise ValueError(f"grid sieve sizes must be ≥ 2 finite sizes > 0 m, strictly descending, got {up}")
    if cum.shape != up.shape or not np.all(np.isfinite(cum)):
        raise ValueError(f"predicted passing must be {up.size} finite values (one per sieve), got {cum}")
    if not np.all(np.isfinite(size)) or np.any(size <= 0):
        raise ValueError(f"sizes must be finite and > 0 m, got {size}")
    inside = np.interp(np.log10(np.clip(size, up[-1], up[0])), np.log10(up[::-1]), cum[::-1])
    below = max(float(cum[-1]), 0.0) * size / up[-1]
    return np.where(size > up[0], 1.0, np.where(size < up[-1], below, inside))


def misfit_function(
    predict: Predictor, measured: Sequence[MeasuredPSD], sizes_of_prediction_m: ArrayLike
) -> Callable[[float], float]:
    """S(ξ): the summed squared passing residuals over all windows and their measured sizes."""
    grid = np.asarray(sizes_of_prediction_m, dtype=float)
    shape = (len(measured), grid.size)

    def misfit(xi: float) -> float:
        xi = float(xi)  # the predictor always gets a Python float
        pred = np.asarray(predict(xi), dtype=float)
        if pred.shape != shape:
            raise ValueError(
                f"predict({xi!r}) returned shape {pred.shape}; expected {shape} (windows, prediction sizes)"
            )
        if not np.all(np.isfinite(pred)):
            raise ValueError(f"predict({xi!r}) returned non-finite passing values")
        pairs = zip(pred, measured, strict=True)
        return float(
            sum(np.sum((m.passing - predicted_passing_at(grid, p, m.sizes_m)) ** 2) for p, m in pairs)
        )

    return misfit


@dataclass(frozen=True)
class XiFit:
    """Result of :func:`fit_xi`. ``xi`` is ``None`` when the misfit is flat (nothing identified)."""

    xi: float | None
    interval_low: float | None
    interval_high: float | None
    misfit_min: float
    n_points: int
    residual_sd: float
    identifiable: bool
    at_bound: bool
    message: str
    scan_xi: NDArray[np.float64]
    scan_misfit: NDArray[np.float64]
    bounds: tuple[float, float]
    confidence: float
    misfit_threshold: float | None
    n_windows: int

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict (arrays as lists, open interval ends as ``null``)."""

        def plain(value: Any) -> Any:
            if isinstance(value, np.ndarray | tuple):
                return [float(v) for v in value]
            return float(value) if isinstance(value, float | np.floating) else value

        return {key: plain(value) for key, value in self.__dict__.items()}


def fit_xi(
    predict: Predictor,
    measured: Sequence[MeasuredPSD],
    sizes_of_prediction_m: ArrayLike,
    bounds: tuple[float, float] = (1e-4, 1.0),
    n_scan: int = 41,
    confidence: float = 0.95,
    flat_tolerance: float = FLAT_TOLERANCE,
) -> XiFit:
    """Least-squares ξ and its profile confidence interval (module doc).

    ``predict(xi)`` returns cumulative passing at ``sizes_of_prediction_m`` (descending sieve sizes),
    shape (windows, sizes), one row per entry of ``measured`` in the same order.
    """
    lo = checks.positive("bounds[0]", bounds[0])
    hi = checks.positive("bounds[1]", bounds[1])
    if lo >= hi:
        raise ValueError(f"bounds must be (low, high) with 0 < low < high, got {bounds!r}")
    if isinstance(n_scan, bool) or not isinstance(n_scan, int) or n_scan < 3:
        raise ValueError(f"n_scan must be an integer ≥ 3, got {n_scan!r}")
    checks.in_range("confidence", confidence, 0.0, 1.0, low_open=True, high_open=True)
    if len(measured) == 0:
        raise ValueError("fit_xi needs at least one measured PSD")
    n_points = sum(m.n_points for m in measured)
    s_of = misfit_function(predict, measured, sizes_of_prediction_m)
    scan_xi = np.geomspace(lo, hi, n_scan)
    scan_xi[[0, -1]] = lo, hi
    scan_s = np.array([s_of(x) for x in scan_xi])
    s_min = float(scan_s.min())
    s_range = (float(scan_s.max()) - s_min) / max(s_min, np.finfo(float).tiny)
    xi_hat: float | None = None
    low = high = threshold = None
    at_edge = False
    if s_range < flat_tolerance:
        message = (
            f"misfit varies by only {s_range:.2g} (relative) over ξ in [{lo:g}, {hi:g}]: "
            "ξ is not identifiable from these data; no optimum reported"
        )
    else:
        xi_hat, s_min = _refine(s_of, scan_xi, scan_s)
        at_edge = any(abs(math.log(xi_hat / v)) < 1e-6 for v in (lo, hi))
        threshold = s_min * (1.0 + float(stats.f.ppf(confidence, 1, n_points - 1)) / (n_points - 1))
        low = _interval_end(s_of, threshold, xi_hat, scan_xi, scan_s, outward=-1)
        high = _interval_end(s_of, threshold, xi_hat, scan_xi, scan_s, outward=+1)
        message = _message(xi_hat, low, high, at_edge, (lo, hi), confidence, n_points)
    return XiFit(
        xi=xi_hat,
        interval_low=low,
        interval_high=high,
        misfit_min=s_min,
        n_points=n_points,
        residual_sd=math.sqrt(s_min / (n_points - 1)),
        identifiable=xi_hat is not None and not at_edge and (low is not None or high is not None),
        at_bound=xi_hat is not None and (at_edge or low is None or high is None),
        message=message,
        scan_xi=scan_xi,
        scan_misfit=scan_s,
        bounds=(lo, hi),
        confidence=float(confidence),
        misfit_threshold=threshold,
        n_windows=len(measured),
    )


def _refine(
    s_of: Callable[[float], float], scan_xi: NDArray[np.float64], scan_s: NDArray[np.float64]
) -> tuple[float, float]:
    """Best scan point refined by bounded Brent on ln ξ between its neighbours: (ξ, S)."""
    k = int(np.argmin(scan_s))
    a, b = scan_xi[max(k - 1, 0)], scan_xi[min(k + 1, scan_xi.size - 1)]
    res = optimize.minimize_scalar(
        lambda t: s_of(math.exp(t)),
        bounds=(math.log(a), math.log(b)),
        method="bounded",
        options={"xatol": LOG_XTOL},
    )
    if res.fun < scan_s[k]:
        return math.exp(res.x), float(res.fun)
    return float(scan_xi[k]), float(scan_s[k])


def _interval_end(
    s_of: Callable[[float], float],
    threshold: float,
    xi_hat: float,
    scan_xi: NDArray[np.float64],
    scan_s: NDArray[np.float64],
    outward: int,
) -> float | None:
    """Nearest crossing of the threshold beyond ``xi_hat`` on one side; ``None`` if none before the bound."""
    beyond = scan_xi < xi_hat if outward < 0 else scan_xi > xi_hat
    order = np.flatnonzero(beyond)[:: -1 if outward < 0 else 1]
    inner = math.log(xi_hat)
    for j in order:
        outer = math.log(scan_xi[j])
        if scan_s[j] > threshold:
            lo_t, hi_t = sorted((inner, outer))
            root = optimize.brentq(lambda t: s_of(math.exp(t)) - threshold, lo_t, hi_t, xtol=LOG_XTOL)
            return math.exp(root)
        inner = outer
    return None


def _end(value: float | None) -> str:
    return "open" if value is None else f"{value:.4g}"


def _message(
    xi: float,
    low: float | None,
    high: float | None,
    optimum_at_bound: bool,
    bounds: tuple[float, float],
    confidence: float,
    n_points: int,
) -> str:
    text = f"ξ = {xi:.4g}, {confidence:.0%} interval [{_end(low)}, {_end(high)}] from {n_points} points"
    if optimum_at_bound:
        side, op, other = (
            ("lower", "≤", high) if abs(math.log(xi / bounds[0])) < 1e-6 else ("upper", "≥", low)
        )
        limit = "no limit" if other is None else f"ξ {op} {other:.4g}"
        return (
            f"{text}: best fit on the {side} search bound, so ξ is not identifiable within "
            f"[{bounds[0]:g}, {bounds[1]:g}]; the data give only {limit}"
        )
    if low is None and high is None:
        return (
            f"{text}: the misfit stays under the {confidence:.0%} threshold over all of "
            f"[{bounds[0]:g}, {bounds[1]:g}], so ξ is not identifiable from these data (the optimum is noise)"
        )
    for end, name, bound in ((low, "below", bounds[0]), (high, "above", bounds[1])):
        if end is None:
            text += f"; interval open {name}: the misfit stays under the threshold up to the bound {bound:g}"
    return text


def synthetic_measured(
    predicted_passing_at_sizes: ArrayLike,
    sizes_m: ArrayLike,
    noise_sd: float,
    seed: int,
    note: str = "",
    correlation: float = 0.0,
) -> MeasuredPSD:
    """A SYNTHETIC measured curve: prediction + Gaussian noise of sd ``noise_sd`` per point (fraction
    passing), AR(1)-correlated from coarse to fine with ``correlation`` between neighbouring sieves
    (e_k = ρ e_{k−1} + √(1 − ρ²) η_k: one mis-sieved class moves its neighbours too).

    Points are put in decreasing size order, the noise drawn with ``numpy.random.default_rng(seed)``
    in that order (the same seed gives the same standard-normal draws for any ``noise_sd``), then
    clipped to [0, 1] and made monotone by a running minimum from coarse to fine (a fine point never
    passes more than a coarser one; this biases noisy fine tails slightly low). The comment marks
    the result SYNTHETIC, with ``note`` (e.g. ``"from xi = 0.05"``), the noise and the seed.
    """
    sd = checks.non_negative("noise_sd", noise_sd)
    rho = checks.in_range("correlation", correlation, 0.0, 1.0, high_open=True)
    sizes = np.asarray(sizes_m, dtype=float)
    pred = np.asarray(predicted_passing_at_sizes, dtype=float)
    if sizes.ndim != 1 or pred.shape != sizes.shape:
        raise ValueError(f"prediction and sizes must be 1-D of equal length, got {pred.shape}, {sizes.shape}")
    order = np.argsort(-sizes, kind="stable")
    shocks = np.random.default_rng(seed).normal(0.0, 1.0, sizes.size)
    noise = np.empty(sizes.size)
    previous = 0.0
    for k, shock in enumerate(shocks):
        previous = shock if k == 0 else rho * previous + math.sqrt(1.0 - rho * rho) * shock
        noise[k] = previous
    passing = np.minimum.accumulate(np.clip(pred[order] + sd * noise, 0.0, 1.0))
    correlated = f", correlation {rho:g} between neighbouring sieves" if rho else ""
    comment = (
        f"SYNTHETIC: made by cavefrag{' ' + note if note else ''} plus noise sd {sd:g}{correlated} "
        f"(seed {seed}), clipped to [0, 1], running minimum coarse to fine"
    )
    return MeasuredPSD(sizes[order], passing, comments=(comment,), synthetic=True)


__all__ = [
    "FLAT_TOLERANCE",
    "XiFit",
    "fit_xi",
    "misfit_function",
    "predicted_passing_at",
    "synthetic_measured",
]
