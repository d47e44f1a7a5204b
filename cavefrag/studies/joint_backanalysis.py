"""Back-analysis of ξ jointly with the inputs that move the drawpoint PSD most (docs/backanalysis.md).

ξ alone, fitted with everything else held at the config's values, absorbs every error of the other
inputs: a primary PSD 10 % coarser than assumed moves it by half while its interval stays narrow. So
ξ is fitted here together with nuisance inputs (``measured.fit_with``, by default the primary x50 and
the Hardin strength), each with its prior from the mine's ``uncertainty.inputs``, and the posterior

    p(ξ, θ, ρ | data) ∝ L(ξ, θ, ρ) · p(θ) · p(ξ) · p(ρ)

is evaluated on a grid (no sampler): ξ log-uniform on ``measured.xi_bounds``; each nuisance at the
normal scores of its prior (value = prior quantile Φ(z), weight = the normal density of z, so any of
the uncertainty section's distributions works); ρ, the AR(1) correlation of the sieving error model
(:mod:`cavefrag.hybrid.sieving_error`: residuals of passing, σ integrated out), on its own nodes. The
forward model is the uncertainty study's
:class:`~cavefrag.studies.uncertainty.sampled_model.SampledModel` (the DEM histories fixed), run once
on :data:`~cavefrag.studies.joint_predictions.XI_MODEL_NODES` ξ ×
:data:`~cavefrag.studies.joint_predictions.MODEL_SCORES` per nuisance
(:class:`~cavefrag.studies.joint_predictions.PredictionGrid`, independent of the data); the
posterior is first found on those nodes, then resolved on :data:`XI_FINE_NODES` ξ and as many nodes
as :data:`FINE_SCORES` per nuisance, each axis over the model nodes that hold the posterior's mass,
the predictions there by cubic splines along each axis (tested against the model).

Reported: ξ's marginal median and equal-tailed interval, each nuisance's, the posterior correlation
of ln ξ with each nuisance (ln of its value), ρ's posterior mean, and flags: an interval end on a
search bound (open), and a trade-off (|correlation| ≥ :data:`TRADE_OFF`: the data cannot separate ξ
from that input, only a combination of the two).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import interpolate, stats

from cavefrag.hybrid import sieving_error
from cavefrag.hybrid.sieving_error import ar1_quadratic_forms, log_likelihood
from cavefrag.studies.joint_predictions import (
    MODEL_SCORES,
    XI_MODEL_NODES,
    Campaign,
    PredictionGrid,
    nuisance_values,
)
from cavefrag.studies.uncertainty.input_keys import XI_KEY

FINE_SCORES = np.linspace(-3.5, 3.5, 29)
"""Nuisance nodes of the final posterior: this many, over the model nodes that hold its mass (the
full range shown here; predictions by cubic spline)."""
XI_FINE_NODES = 61
"""ξ nodes of the final posterior, over the model nodes that hold its mass (cubic spline in ln ξ)."""
MASS_CUT = 1e-4
"""The final axes span the model nodes whose marginal posterior exceeds this share of the largest."""
TRADE_OFF = 0.8
"""|corr(ln ξ, nuisance)| from which ξ and that input are flagged as not separable by the data."""


def trapezoid_log_weights(count: int, density: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """Normalised ln weights of ``count`` equally spaced nodes (trapezoid rule: the end nodes stand for
    half a cell), times ``density`` at the nodes when given."""
    weights = np.ones(count) if density is None else np.asarray(density, dtype=float).copy()
    weights[[0, -1]] *= 0.5
    return np.log(weights / weights.sum())


def log_posterior(
    predicted: Sequence[NDArray[np.float64]],
    campaigns: Sequence[Campaign],
    log_priors: Sequence[NDArray[np.float64]],
) -> NDArray[np.float64]:
    """ln p(nodes …, ρ | data) up to a constant from each campaign's predicted passing at its sieves
    (nodes …, m) and each axis's ln prior weights: :func:`log_likelihood` + priors (module doc)."""
    forms = [ar1_quadratic_forms(c.passing - p) for p, c in zip(predicted, campaigns, strict=True)]
    out = log_likelihood(np.stack(forms, axis=-2), [c.n_points for c in campaigns])
    for k, log_prior in enumerate(log_priors):
        shape = [1] * out.ndim
        shape[k] = log_prior.size
        out = out + log_prior.reshape(shape)
    return out - math.log(len(sieving_error.AR1_RHOS))


def _weights(log_post: NDArray[np.float64]) -> NDArray[np.float64]:
    w = np.exp(log_post - log_post.max())
    return w / w.sum()


def _cell_edges(nodes: NDArray[np.float64]) -> NDArray[np.float64]:
    """Edges of the cells of equally spaced nodes: midpoints, the outer cells clipped at the end nodes."""
    return np.concatenate([[nodes[0]], 0.5 * (nodes[1:] + nodes[:-1]), [nodes[-1]]])


def log_quantiles(
    log_nodes: NDArray[np.float64], mass: NDArray[np.float64], probs: Sequence[float]
) -> list[float]:
    """Quantiles (in the node unit, ln) of a marginal given as ``mass`` at equally spaced ``log_nodes``
    (each node's mass spread evenly over its cell, the outer cells clipped at the end nodes)."""
    edges = _cell_edges(log_nodes)
    cdf = np.concatenate([[0.0], np.cumsum(mass)])
    return [float(np.interp(p, cdf, edges)) for p in probs]


def _refined(
    values: NDArray[np.float64], axis: int, old: NDArray[np.float64], new: NDArray[np.float64]
) -> NDArray[np.float64]:
    return interpolate.CubicSpline(old, values, axis=axis)(new)


@dataclass(frozen=True)
class JointFit:
    """Result of :func:`fit_joint` (values in each key's unit; ``correlations`` of ln ξ with ln of
    each nuisance; ``marginal_density`` per unit ln ξ at ``marginal_xi``; ``joint_marginals[key]``
    the posterior mass on the (ξ node, that input's node) grid; ``marginals[key]`` the posterior mass
    at each node of ξ and of every fitted input, what ``from_backanalysis`` samples)."""

    xi: float
    interval_low: float | None
    interval_high: float | None
    confidence: float
    nuisances: dict[str, dict[str, float]]
    correlations: dict[str, float]
    rho_mean: float
    residual_sd: float
    n_points: int
    n_campaigns: int
    identifiable: bool
    at_bound: bool
    trade_off: list[str]
    message: str
    marginal_xi: NDArray[np.float64]
    marginal_density: NDArray[np.float64]
    joint_marginals: dict[str, dict[str, list]]
    marginals: dict[str, dict[str, list]]
    bounds: tuple[float, float]
    predictions: int

    def to_json(self) -> dict[str, Any]:
        out = dict(self.__dict__)
        out["marginal_xi"] = [float(v) for v in self.marginal_xi]
        out["marginal_density"] = [float(v) for v in self.marginal_density]
        out["bounds"] = [float(v) for v in self.bounds]
        return out


def fit_joint(grid: PredictionGrid, campaigns: Sequence[Campaign], confidence: float = 0.95) -> JointFit:
    """The grid posterior of (ξ, nuisances, ρ) for ``campaigns`` and its summaries (module doc)."""
    if not campaigns:
        raise ValueError("the joint back-analysis needs at least one measured sieving")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
    n_other = len(grid.nuisances)
    coarse = [grid.at_sieves(c) for c in campaigns]
    model_priors = [trapezoid_log_weights(XI_MODEL_NODES)]
    model_priors += [trapezoid_log_weights(MODEL_SCORES.size, stats.norm.pdf(MODEL_SCORES))] * n_other
    coarse_weights = _weights(log_posterior(coarse, campaigns, model_priors)).sum(axis=-1)
    lo_node, hi_node = _holding_mass(coarse_weights, 0)
    log_xi = np.linspace(grid.log_xi[lo_node], grid.log_xi[hi_node], XI_FINE_NODES)
    scores = []
    for k in range(1, n_other + 1):
        lo, hi = _holding_mass(coarse_weights, k)
        scores.append(np.linspace(MODEL_SCORES[lo], MODEL_SCORES[hi], FINE_SCORES.size))
    fine = []
    for p in coarse:
        p = _refined(p, 0, grid.log_xi, log_xi)
        for k, z in enumerate(scores, start=1):
            p = _refined(p, k, MODEL_SCORES, z)
        fine.append(p)
    priors = [trapezoid_log_weights(XI_FINE_NODES)]
    priors += [trapezoid_log_weights(z.size, stats.norm.pdf(z)) for z in scores]
    post = log_posterior(fine, campaigns, priors)
    weights = _weights(post)
    node_weights = weights.sum(axis=-1)
    xi_mass = node_weights.reshape(XI_FINE_NODES, -1).sum(axis=1)
    tail = 0.5 * (1.0 - confidence)
    q_low, q_mid, q_high = log_quantiles(log_xi, xi_mass, (tail, 0.5, 1.0 - tail))
    step = float(grid.log_xi[1] - grid.log_xi[0])
    open_low = bool(lo_node == 0 and q_low - grid.log_xi[0] < step)
    open_high = bool(hi_node == XI_MODEL_NODES - 1 and grid.log_xi[-1] - q_high < step)
    values = [np.exp(log_xi), *(nuisance_values(n, z) for n, z in zip(grid.nuisances, scores, strict=True))]
    mesh = np.meshgrid(*values, indexing="ij")
    summaries, correlations, joints = {}, {}, {}
    marginals = {XI_KEY: {"values": values[0].tolist(), "mass": xi_mass.tolist()}}
    for k, item in enumerate(grid.nuisances, start=1):
        joint = node_weights.sum(axis=tuple(j for j in range(1, n_other + 1) if j != k))
        joints[item.key] = {"values": [float(v) for v in values[k]], "mass": joint.tolist()}
        mass = joint.sum(axis=0)
        marginals[item.key] = {"values": values[k].tolist(), "mass": mass.tolist()}
        centres = np.cumsum(mass) - 0.5 * mass
        low, median, high = (float(np.interp(q, centres, values[k])) for q in (tail, 0.5, 1.0 - tail))
        summaries[item.key] = {"median": median, "low": low, "high": high}
        other = np.log(mesh[k]) if np.all(mesh[k] > 0.0) else mesh[k]
        correlations[item.key] = _correlation(np.log(mesh[0]), other, node_weights)
    best = np.unravel_index(int(np.argmax(post)), post.shape)
    fit = JointFit(
        xi=math.exp(q_mid),
        interval_low=None if open_low else math.exp(q_low),
        interval_high=None if open_high else math.exp(q_high),
        confidence=confidence,
        nuisances=summaries,
        correlations=correlations,
        rho_mean=_rho_mean(weights),
        residual_sd=_residual_sd([p[best[:-1]] for p in fine], campaigns),
        n_points=sum(c.n_points for c in campaigns),
        n_campaigns=len(campaigns),
        identifiable=not (open_low and open_high),
        at_bound=open_low or open_high,
        trade_off=[key for key, r in correlations.items() if abs(r) >= TRADE_OFF],
        message="",
        marginal_xi=np.exp(log_xi),
        marginal_density=xi_mass / np.diff(_cell_edges(log_xi)),
        joint_marginals=joints,
        marginals=marginals,
        bounds=grid.bounds,
        predictions=grid.model_runs,
    )
    return _with_message(fit)


def _rho_mean(weights: NDArray[np.float64]) -> float:
    rhos = np.asarray(sieving_error.AR1_RHOS)
    return float(np.sum(weights.reshape(-1, rhos.size).sum(axis=0) * rhos))


def _holding_mass(weights: NDArray[np.float64], axis: int) -> tuple[int, int]:
    """First and last node along ``axis`` whose marginal exceeds :data:`MASS_CUT` of the largest,
    widened by one node each way (within the axis)."""
    marginal = weights.sum(axis=tuple(j for j in range(weights.ndim) if j != axis))
    kept = np.flatnonzero(marginal >= MASS_CUT * marginal.max())
    return max(int(kept[0]) - 1, 0), min(int(kept[-1]) + 1, marginal.size - 1)


def _correlation(x: NDArray[np.float64], y: NDArray[np.float64], w: NDArray[np.float64]) -> float:
    mx, my = np.sum(w * x), np.sum(w * y)
    cov = np.sum(w * (x - mx) * (y - my))
    var = np.sum(w * (x - mx) ** 2) * np.sum(w * (y - my) ** 2)
    return float(cov / math.sqrt(var)) if var > 0.0 else 0.0


def _residual_sd(predicted: Sequence[NDArray[np.float64]], campaigns: Sequence[Campaign]) -> float:
    """RMS passing residual at the posterior mode (fraction), from each campaign's prediction there."""
    r = np.concatenate([c.passing - p for p, c in zip(predicted, campaigns, strict=True)])
    return float(np.sqrt(np.mean(r**2)))


def _end(value: float | None) -> str:
    return "open" if value is None else f"{value:.2g}"


def _with_message(fit: JointFit) -> JointFit:
    text = (
        f"ξ = {fit.xi:.2g}, {fit.confidence:.0%} interval [{_end(fit.interval_low)}, "
        f"{_end(fit.interval_high)}] from {fit.n_campaigns} sieving(s), fitted with "
        + (", ".join(fit.nuisances) or "nothing else")
    )
    if not fit.identifiable:
        text += (
            f": the posterior spreads over the whole search range {list(fit.bounds)}, ξ is not identifiable"
        )
    elif fit.at_bound:
        text += ": the interval reaches a search bound (open there)"
    for key in fit.trade_off:
        text += (
            f"; ξ and {key} trade off (correlation {fit.correlations[key]:+.2f}): the data fix a combination"
        )
    return JointFit(**{**fit.__dict__, "message": text})


__all__ = [
    "TRADE_OFF",
    "JointFit",
    "fit_joint",
    "log_posterior",
    "log_quantiles",
    "trapezoid_log_weights",
]
