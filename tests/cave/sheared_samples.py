"""A packing sheared in steps and sampled as the cave reader samples it, the input of the history
tests (``tests/cave/test_histories.py``, ``tests/cave/test_history_file.py``): three samples 1.5 months
apart, each after the first a simple shear of :data:`D_GAMMA` of the one before plus 1 m of translation
along x, at the mean stresses :data:`PRESSURES` (σ_xy = :data:`TAU` in the middle one), and the element
table a :class:`HistoryAccumulator` streams from them."""

from __future__ import annotations

import math

import numpy as np

from cavefrag.cave.histories import HistoryAccumulator
from cavefrag.cave.history_sample import Sample
from cavefrag.cave.zones import ZoneThresholds
from tests.cave.affine_packings import CAVE, deform, packing, simple_shear

PHI = 0.6
GAMMA = 0.05
D_GAMMA = GAMMA  # the shear strain of each simple-shear step (exact for simple shear)
SHEARING = ZoneThresholds(shear_rate_per_month=0.01, speed_m_per_month=1e3)
MONTHS = (0.0, 1.5, 3.0)
PRESSURES = (1.0e6, 2.0e6, 4.0e6)
TAU = 3.0e5  # σ_xy of sample 1


def scene(seed=0):
    x0, lo, hi = packing(10, 10, 6, seed=seed)
    rng = np.random.default_rng(seed)
    ids = 7 * np.arange(len(x0), dtype=np.int64) + 3
    radius = rng.uniform(1.0, 2.0, len(x0))
    positions = [x0]
    for _ in MONTHS[1:]:
        step = deform(positions[-1], simple_shear(GAMMA), (hi + lo) / 2, lo, hi, CAVE, (1.0, 0.0, 0.0))
        positions.append(step)
    return ids, radius, positions, lo, hi


def make_sample(month, ids, x, radius, p, tau=0.0, rows=None):
    """A sample with hydrostatic stress p (compression) and σ_xy = τ, LIGGGHTS sign and Pa·m³ scaling."""
    rows = np.arange(len(ids)) if rows is None else rows
    bulk_volume = 4.0 / 3.0 * math.pi * radius[rows] ** 3 / PHI
    s = np.zeros((len(rows), 6))
    s[:, :3] = (-p * bulk_volume)[:, None]
    s[:, 3] = -tau * bulk_volume
    return Sample(month, ids[rows], x[rows], radius[rows], 1000.0 * radius[rows], s)


def accumulate(path, samples, thresholds=SHEARING):
    *_, lo, hi = scene()
    acc = HistoryAccumulator(path, lo, hi, CAVE, PHI, thresholds, attrs={"run": "test"}, config_hash="abc")
    for sample in samples:
        acc.add(sample)
    return acc.close()


def shuffled_samples():
    ids, radius, positions, _, _ = scene()
    rng = np.random.default_rng(5)
    return [
        make_sample(m, ids, x, radius, p, TAU if k == 1 else 0.0, rng.permutation(len(ids)))
        for k, (m, x, p) in enumerate(zip(MONTHS, positions, PRESSURES, strict=True))
    ]
