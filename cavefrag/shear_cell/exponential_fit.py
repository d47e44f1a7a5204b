"""Least-squares exponential decay y(Γ) = A exp(−k Γ), eq. (4), with standard errors and fit quality.

Used for the DEM ensemble ⟨M⟩(Γ) (k = ξω̂, :mod:`cavefrag.shear_cell.attrition`) and for the
laboratory fraction retained on the largest sieve (k = α_B, :mod:`cavefrag.shear_cell.lab`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import curve_fit


@dataclass(frozen=True)
class ExponentialFit:
    """Least-squares fit of y(Γ) = A exp(−k Γ), eq. (4) (DEM: k = ξω̂; laboratory: k = α_B).

    ``rate`` k is per unit shear strain. Standard errors come from the covariance of the least-squares fit
    (scaled by the residual variance, ``curve_fit(absolute_sigma=False)``); they measure misfit scatter, not
    the sampling error of the DEM ensemble. ``r2`` = 1 − SS_res/SS_tot of the fit on y itself (NaN if y is
    constant); ``rms_residual`` = √(SS_res/n).
    """

    amplitude: float
    amplitude_se: float
    rate: float
    rate_se: float
    r2: float
    rms_residual: float
    n_points: int


def _log_linear_start(gamma: NDArray[np.float64], y: NDArray[np.float64]) -> tuple[float, float]:
    """Starting values (A, k) from ln y = ln A − k Γ, weighted by y (≈ equal weights on y itself)."""
    positive = y > 0.0
    if np.count_nonzero(positive) < 2 or np.ptp(gamma[positive]) == 0.0:
        return float(np.max(y)), 0.0
    g, yp = gamma[positive], y[positive]
    slope, intercept = np.polyfit(g, np.log(yp), 1, w=yp)
    return float(np.exp(intercept)), float(-slope)


def fit_exponential(strain: ArrayLike, mean_mass: ArrayLike) -> ExponentialFit:
    """Fit eq. (4), y(Γ) = A exp(−k Γ), by least squares on y (scipy ``curve_fit``).

    Conditioning: very slow decays (k·Γ_max ~ 1e-5, y ≈ 1 − 1e-5) would leave k far below A in magnitude,
    and the optimiser's relative step tolerance would then stop on A before k has converged. The fit is
    therefore done in the scaled parameters a = A/A_0, b = k/k_0 (both O(1)), where A_0, k_0 come from a
    weighted log-linear fit (exact for exact exponentials); for k_0 ≈ 0 the scale 1/Γ_span is used.
    Covariances are transformed back with diag(A_0, k_0).

    Parameters
    ----------
    strain:
        Shear strains Γ (≥ 0 is not required here; finite, not all equal), at least 3 points.
    mean_mass:
        y at each strain, finite, with at least two positive values.
    """
    gamma = np.asarray(strain, dtype=float)
    y = np.asarray(mean_mass, dtype=float)
    if gamma.ndim != 1 or y.shape != gamma.shape:
        raise ValueError(f"strain and mean_mass must be 1-D of equal length, got {gamma.shape} and {y.shape}")
    n = gamma.shape[0]
    if n < 3:
        raise ValueError(f"fit_exponential needs at least 3 points for 2 parameters, got n_points = {n}")
    if not np.all(np.isfinite(gamma)):
        raise ValueError(f"strain must be finite, got {float(gamma[~np.isfinite(gamma)][0])!r}")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"mean_mass must be finite, got {float(y[~np.isfinite(y)][0])!r}")
    span = float(np.ptp(gamma))
    if span == 0.0:
        raise ValueError(f"strain must not be constant, got all values = {float(gamma[0])!r}")
    if np.count_nonzero(y > 0.0) < 2:
        raise ValueError(f"mean_mass needs at least two positive values, got max {float(np.max(y))!r}")

    a0, k0 = _log_linear_start(gamma, y)
    amp_scale = a0 if a0 > 0.0 else float(np.max(np.abs(y)))
    rate_scale = abs(k0) if abs(k0) * span > 1e-12 else 1.0 / span

    def model(g: NDArray[np.float64], a: float, b: float) -> NDArray[np.float64]:
        return amp_scale * a * np.exp(-rate_scale * b * g)

    popt, pcov = curve_fit(model, gamma, y, p0=(a0 / amp_scale, k0 / rate_scale), method="lm", maxfev=10_000)
    scale = np.array([amp_scale, rate_scale])
    params = popt * scale
    cov = pcov * np.outer(scale, scale)
    residual = y - model(gamma, *popt)
    ss_res = float(np.sum(residual**2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0.0 else float("nan")
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None)) if np.all(np.isfinite(cov)) else np.full(2, np.inf)
    return ExponentialFit(
        amplitude=float(params[0]),
        amplitude_se=float(se[0]),
        rate=float(params[1]),
        rate_se=float(se[1]),
        r2=float(r2),
        rms_residual=math.sqrt(ss_res / n),
        n_points=n,
    )
