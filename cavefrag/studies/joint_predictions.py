"""What the joint back-analysis of ξ needs from the model (:mod:`cavefrag.studies.joint_backanalysis`):
the measured sievings as campaigns, and the uncertainty study's
:class:`~cavefrag.studies.uncertainty.sampled_model.SampledModel` (the DEM histories fixed) run once on
:data:`XI_MODEL_NODES` log-spaced ξ × :data:`MODEL_SCORES` per nuisance input (each nuisance at the
normal scores of its prior: value = prior quantile Φ(z)), independent of the data; and the drawpoint
passing at ξ alone for the least-squares fit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from cavefrag.comminution import psd
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.sieving_error import interpolation_operator
from cavefrag.studies.uncertainty.input_keys import XI_KEY
from cavefrag.studies.uncertainty.inputs import UncertainInput
from cavefrag.studies.uncertainty.sampled_model import CHUNK_VALUES, SampledModel

MODEL_SCORES = np.linspace(-3.5, 3.5, 15)
"""Normal scores of each nuisance input's model nodes (prior quantiles Φ(z))."""
XI_MODEL_NODES = 33
"""Model runs along ln ξ over the search bounds."""
DRAWPOINT = 1 + CAVE_STAGES.index("drawpoint")


@dataclass(frozen=True)
class Campaign:
    """One measured sieving: its window's row in the model's windows, sieve sizes (m, descending)
    and cumulative passing (fractions)."""

    window_row: int
    sizes_m: NDArray[np.float64]
    passing: NDArray[np.float64]

    @property
    def n_points(self) -> int:
        return int(self.sizes_m.size)


def nuisance_values(item: UncertainInput, scores: NDArray[np.float64]) -> NDArray[np.float64]:
    """The prior quantiles of ``item`` at normal scores ``scores``."""
    if item.distribution.is_point:
        raise ValueError(f"{item.key}: its uncertainty distribution is a point; it cannot be fitted")
    return item.distribution.ppf(stats.norm.cdf(scores))


@dataclass(frozen=True)
class PredictionGrid:
    """The model's drawpoint passing (ξ nodes, nuisance nodes …, windows, n) at :data:`XI_MODEL_NODES`
    log-spaced ξ over ``bounds`` and every nuisance at :data:`MODEL_SCORES`: what a fit needs from
    the model, independent of the data (so one grid serves every campaign of a benchmark)."""

    bounds: tuple[float, float]
    nuisances: tuple[UncertainInput, ...]
    passing: NDArray[np.float64]
    grid_upper_m: NDArray[np.float64]

    @classmethod
    def build(
        cls, model: SampledModel, bounds: tuple[float, float], nuisances: Sequence[UncertainInput]
    ) -> PredictionGrid:
        low, high = (float(b) for b in bounds)
        if not 0.0 < low < high:
            raise ValueError(f"ξ bounds must satisfy 0 < low < high, got [{low!r}, {high!r}]")
        axes = [
            np.geomspace(low, high, XI_MODEL_NODES),
            *(nuisance_values(n, MODEL_SCORES) for n in nuisances),
        ]
        keys = [XI_KEY, *(n.key for n in nuisances)]
        mesh = np.meshgrid(*axes, indexing="ij")
        flat = {key: m.ravel() for key, m in zip(keys, mesh, strict=True)}
        count = mesh[0].size
        per_sample = max(model.pairs.count * model.grid.n, model.elements.masses_kg.size)
        chunk = int(max(1, min(2048, CHUNK_VALUES // per_sample)))
        out = np.empty((count, len(model.elements.window_labels), model.grid.n))
        for start in range(0, count, chunk):
            stop = min(count, start + chunk)
            out[start:stop] = psd.passing(
                model.cave_stages({k: v[start:stop] for k, v in flat.items()})[:, :, DRAWPOINT]
            )
        passing = out.reshape(*mesh[0].shape, *out.shape[1:])
        return cls((low, high), tuple(nuisances), passing, np.asarray(model.grid.upper_m, dtype=float))

    @property
    def log_xi(self) -> NDArray[np.float64]:
        return np.linspace(math.log(self.bounds[0]), math.log(self.bounds[1]), XI_MODEL_NODES)

    @property
    def model_runs(self) -> int:
        return int(np.prod(self.passing.shape[:-2]))

    def at_sieves(self, campaign: Campaign) -> NDArray[np.float64]:
        """Predicted passing at the campaign's sieves on the model nodes (ξ, nuisances …, m)."""
        weights, offset = interpolation_operator(self.grid_upper_m, campaign.sizes_m)
        return self.passing[..., campaign.window_row, :] @ weights.T + offset


def least_squares_predictor(
    model: SampledModel, campaigns: Sequence[Campaign]
) -> tuple[Callable[[float], NDArray[np.float64]], Callable[[], int]]:
    """``predict(ξ)`` for :func:`cavefrag.hybrid.backanalysis.fit_xi` (drawpoint passing of each
    campaign's window, every other input at the config's value) and a count of its calls."""
    rows = [c.window_row for c in campaigns]
    calls = [0]

    def predict(xi: float) -> NDArray[np.float64]:
        calls[0] += 1
        retained = model.cave_stages({XI_KEY: np.array([xi])})[0, :, DRAWPOINT]
        return psd.passing(retained)[rows]

    return predict, lambda: calls[0]


__all__ = [
    "DRAWPOINT",
    "MODEL_SCORES",
    "XI_MODEL_NODES",
    "Campaign",
    "PredictionGrid",
    "least_squares_predictor",
    "nuisance_values",
]
