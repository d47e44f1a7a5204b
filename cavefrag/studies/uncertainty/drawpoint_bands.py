"""P5/P95 bands of each drawpoint's forecast per period (``forecast/drawpoint_bands.csv``, docs/forecast.md).

The same sampled inputs as the sector's bands (:mod:`cavefrag.studies.uncertainty.study`), through the
same sampled model, with the drawn elements grouped by (period, drawpoint) instead of by period: each
group's drawpoint PSD (the last cave stage) per band row of the samples, then the 5th and 95th
percentiles of its P80 and % oversize over those rows. The DEM histories are fixed, so the bands hold
the spread of the material and circuit inputs, not that of another DEM fill (docs/uncertainty.md).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from cavefrag.cave.schedule_csv import drawpoint_name
from cavefrag.comminution import psd
from cavefrag.hybrid.forecast import BAND_COLUMNS
from cavefrag.studies.uncertainty.element_pairs import DrawnElements
from cavefrag.studies.uncertainty.propagation import STATISTICS
from cavefrag.studies.uncertainty.sampled_model import SampledModel
from cavefrag.studies.uncertainty.sampling import InputSamples

BAND_STATISTICS = ("p80_m", "percent_oversize")
"""The forecast's figures that get a band (their names in :data:`STATISTICS`)."""
PERCENTILES = (5.0, 95.0)
"""Written as :data:`cavefrag.hybrid.forecast.BAND_COLUMNS`: each statistic's 5th, then 95th."""
ROWS_PER_CHUNK = 256


def by_drawpoint(elements: DrawnElements) -> tuple[DrawnElements, list[tuple[int, int]]]:
    """``elements`` regrouped by (period, drawpoint), only the groups that drew; and each group's
    (period index, drawpoint index)."""
    if elements.drawpoint is None:
        raise ValueError("per-drawpoint bands need the DEM's drawn elements (cave.loading = dem)")
    drawpoint = np.asarray(elements.drawpoint, dtype=np.int64)
    n_dp = int(drawpoint.max()) + 1
    code = elements.window * n_dp + drawpoint
    groups, index = np.unique(code, return_inverse=True)
    keys = [(int(c // n_dp), int(c % n_dp)) for c in groups]
    labels = tuple(f"{elements.window_labels[p]} {drawpoint_name(k)}" for p, k in keys)
    return dataclasses.replace(elements, window=index.ravel(), window_labels=labels), keys


def drawpoint_bands(
    model: SampledModel,
    samples: InputSamples,
    oversize_m: float,
    element_bins: int | None,
) -> pd.DataFrame:
    """One row per (period, drawpoint) that drew: drawpoint, drawpoint_index, period and
    :data:`BAND_COLUMNS` over the band rows of ``samples`` (SI: m and %)."""
    grouped, keys = by_drawpoint(model.elements)
    per_group = SampledModel.build(model.grid, model.config, model.xi, grouped, element_bins)
    rows = samples.values[samples.band_rows]
    wanted = [STATISTICS.index(name) for name in BAND_STATISTICS]
    stats = []
    for start in range(0, len(rows), ROWS_PER_CHUNK):
        chunk = rows[start : start + ROWS_PER_CHUNK]
        values = {key: chunk[:, k] for k, key in enumerate(samples.keys)}
        drawpoint_psds = per_group.cave_stages(values)[:, :, -1]  # (rows, groups, n)
        stats.append(psd.psd_statistics(model.grid, drawpoint_psds, oversize_m)[..., wanted])
    spread = np.percentile(np.concatenate(stats), PERCENTILES, axis=0)  # (2, groups, statistics)
    table = {
        "drawpoint": [drawpoint_name(k) for _, k in keys],
        "drawpoint_index": [k for _, k in keys],
        "period": [model.elements.window_labels[p] for p, _ in keys],
    }
    names = iter(BAND_COLUMNS)
    for j in range(len(BAND_STATISTICS)):
        for i in range(len(PERCENTILES)):
            table[next(names)] = spread[i, :, j]
    return pd.DataFrame(table)


__all__ = ["BAND_STATISTICS", "PERCENTILES", "by_drawpoint", "drawpoint_bands"]
