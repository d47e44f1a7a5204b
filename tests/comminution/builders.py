"""Inputs and checks shared by the comminution tests, in three sets.

* A small circuit (the device, drop and flowsheet tests): a three-row t-family ore, a 2 m grid, a feed,
  the device specs of a grizzly with a rock breaker, a jaw crusher and drops.
* Batches (the batch-equals-loop tests): a 5 m grid, the default mine's circuit ore with and without the
  Shi–Kojovic size effect, random feeds, one row of a batch of parameters and the loop over rows. A batch
  result must be, bit for bit, the loop over its rows with each row's scalar parameters: an uncertainty
  study pushes S sampled parameter sets through in one call and must get what S runs would give.
* The stability cases (docs/design.md §10, ``tests/stability_cases.py``): a 4 m grid, its
  primary PSD and ore, :func:`strict` (no warning passes silently) and :func:`assert_finite_psd`.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.t_family import TFamily
from tests.t_family_table import example_t_family

# -- a small circuit --------------------------------------------------------------------------------

ORE = OreBreakage(
    60.0,
    0.8,
    TFamily(
        np.array([10, 20, 30.0]),
        {
            2: [35, 59, 76],
            4: [21, 38, 53],
            25: [4.8, 9.8, 15],
            50: [2.7, 5.5, 8.5],
            75: [2.0, 4.0, 6.2],
        },
    ),
)
GRID = psd.sieve_series(2.0, 1e-4)
REP = GRID.representative_m
FEED = psd.rosin_rammler(GRID, 0.4, 1.1)

ROCK_BREAKER = {"type": "crusher", "name": "rock_breaker", "k1_m": 0.3, "k2_m": 0.6, "t10_pct": 10}
SPECS = [
    {
        "type": "grizzly",
        "name": "grizzly",
        "d50c_m": 0.8,
        "alpha": 4.0,
        "bypass": 0.05,
        "oversize": [ROCK_BREAKER],
    },
    {"type": "crusher", "name": "jaw", "k1_m": 0.15, "k2_m": 0.3, "k3": 2.3, "t10_pct": 15.0},
    {"type": "transfer", "name": "conveyors", "drop_height_m": 3.0, "count": 4},
    {"type": "bin", "name": "ore_bin", "drop_height_m": 10.0},
    {"type": "stockpile", "name": "stockpile", "drop_height_m": 20.0},
]


def p50(retained: np.ndarray) -> float:
    return psd.size_at_passing(GRID, retained, 0.5)


def assert_psd(retained: np.ndarray) -> None:
    assert retained.shape == (GRID.n,)
    assert np.all(retained >= 0.0)
    assert abs(retained.sum() - 1.0) <= 1e-12


# -- batches ----------------------------------------------------------------------------------------

BATCH_GRID = psd.sieve_series(5.0, 1e-4)
BATCH_PRIMARY = psd.rosin_rammler(BATCH_GRID, 0.6, 1.1)
BATCH_T_FAMILY = example_t_family()
BATCH_ORE = OreBreakage(62.0, 0.9, BATCH_T_FAMILY)
BATCH_ORE_SK = OreBreakage(62.0, 0.9, BATCH_T_FAMILY, f_mat_kg_per_j_m=0.01)


def random_feeds(rng: np.random.Generator, rows: int) -> np.ndarray:
    """Broad, varied PSDs on :data:`BATCH_GRID`: Rosin–Rammler of random median and spread."""
    x50 = rng.uniform(0.05, 1.5, rows)
    spread = rng.uniform(0.6, 2.0, rows)
    return np.array([psd.rosin_rammler(BATCH_GRID, m, n) for m, n in zip(x50, spread, strict=True)])


def row(values: dict[str, np.ndarray], k: int) -> dict[str, float]:
    return {key: float(v[k]) for key, v in values.items()}


def apply_each(device_for_row: Any, feeds: np.ndarray) -> np.ndarray:
    return np.array([device_for_row(k).apply(BATCH_GRID, feeds[k]) for k in range(feeds.shape[0])])


def assert_rows_conserve_mass(products: np.ndarray, feeds: np.ndarray) -> None:
    assert np.all(products >= 0.0)
    np.testing.assert_allclose(products.sum(axis=-1), feeds.sum(axis=-1), rtol=0.0, atol=1e-12)


# -- the stability cases ----------------------------------------------------------------------------

STABILITY_GRID = psd.sieve_series(4.0, 1e-4)
STABILITY_PRIMARY = psd.rosin_rammler(STABILITY_GRID, 0.6, 1.1)
STABILITY_ORE = OreBreakage(a_pct=62.0, b_t_per_kwh=0.9, t_family=example_t_family())
ROUND_OFF = 1e-12  # mass and ordering hold to this (mass_balance.MASS_TOLERANCE)
ONE_CLASS = {"top": 0, "middle": STABILITY_GRID.n // 2, "pan": STABILITY_GRID.n - 1}
"""Feeds of all mass in one class of :data:`STABILITY_GRID`: the class of each name."""


@contextmanager
def strict() -> Iterator[None]:
    """No warning (numpy overflow, divide, invalid; scipy) may pass silently."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def assert_finite_psd(product: np.ndarray, feed: np.ndarray | None = None) -> None:
    """Finite, non-negative, mass 1 and (given a feed) never coarser than it."""
    assert np.all(np.isfinite(product)) and np.all(product >= 0.0)
    assert np.allclose(product.sum(axis=-1), 1.0, rtol=0.0, atol=ROUND_OFF)
    if feed is not None:
        assert np.all(psd.passing(product) >= psd.passing(feed) - ROUND_OFF)
