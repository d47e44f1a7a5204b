"""Propagation of sampled inputs through the hybrid cave stages and the circuit, DEM histories fixed:
the rows of the samples go in chunks through the sampled model
(:class:`~cavefrag.studies.uncertainty.sampled_model.SampledModel`); kept are the statistics of every
row's PSDs and the PSDs of the band rows, with the deterministic (config) PSDs and their statistics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cavefrag.comminution import psd
from cavefrag.studies.uncertainty.input_keys import XI_KEY
from cavefrag.studies.uncertainty.sampled_model import CHUNK_VALUES, SampledModel
from cavefrag.studies.uncertainty.sampling import InputSamples

STATISTICS = psd.SUMMARY_STATISTICS  # (p50_m, p80_m, percent_below_1mm, percent_oversize)
"""Statistics of every sampled PSD: P50, P80 (m), % finer than 1 mm, % above ``cave.oversize_m``."""


def statistics(grid: psd.SizeGrid, retained: NDArray[np.float64], oversize_m: float) -> NDArray[np.float64]:
    """:data:`STATISTICS` of every PSD of ``retained`` (..., n) → (..., 4) (m, m, %, %): the one
    implementation, :func:`cavefrag.comminution.psd.psd_statistics`."""
    return psd.psd_statistics(grid, retained, oversize_m)


@dataclass(frozen=True)
class Propagated:
    """Every sample's statistics (rows, windows, stages, 4) and the band rows' PSDs
    (band rows, windows, stages, n), with the deterministic (config) PSDs (windows, stages, n)."""

    stage_names: tuple[str, ...]
    window_labels: tuple[str, ...]
    statistics: NDArray[np.float64]
    band_passing: NDArray[np.float64]
    deterministic_passing: NDArray[np.float64]
    deterministic_statistics: NDArray[np.float64]


def propagate(
    model: SampledModel,
    samples: InputSamples,
    oversize_m: float,
    progress: Callable[[int, int], None] | None = None,
) -> Propagated:
    """Run every sample row through ``model`` in chunks; keep statistics of all rows and the PSDs of
    the band rows (as cumulative passing)."""
    rows = samples.values.shape[0]
    per_sample = max(model.pairs.count * model.grid.n, model.elements.masses_kg.size)
    chunk = int(max(1, min(1024, CHUNK_VALUES // per_sample)))
    is_band = np.zeros(rows, dtype=bool)
    is_band[samples.band_rows] = True
    stats_out = None
    band_out = []
    for start in range(0, rows, chunk):
        stop = min(rows, start + chunk)
        values = {key: samples.values[start:stop, k] for k, key in enumerate(samples.keys)}
        psds = model.run(values)
        chunk_stats = statistics(model.grid, psds, oversize_m)
        if stats_out is None:
            stats_out = np.empty((rows, *chunk_stats.shape[1:]))
        stats_out[start:stop] = chunk_stats
        band_out.append(psd.passing(psds[is_band[start:stop]]))
        if progress is not None:
            progress(stop, rows)
    nominal = model.run({XI_KEY: np.array([model.xi])})[0]
    return Propagated(
        model.stage_names,
        model.elements.window_labels,
        stats_out,
        np.concatenate(band_out),
        psd.passing(nominal),
        statistics(model.grid, nominal, oversize_m),
    )


__all__ = [
    "STATISTICS",
    "Propagated",
    "propagate",
    "statistics",
]
