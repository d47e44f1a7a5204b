"""Shared fixtures: a sieve grid, an ore with a JK t-family, a primary PSD."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage, TFamily


def example_t_family() -> TFamily:
    return TFamily(
        np.array([10.0, 20.0, 30.0, 40.0, 50.0]),
        {
            2: np.array([35.0, 59.0, 76.0, 87.0, 94.0]),
            4: np.array([21.0, 38.0, 53.0, 66.0, 77.0]),
            25: np.array([4.8, 9.8, 15.0, 20.5, 26.0]),
            50: np.array([2.7, 5.5, 8.5, 11.8, 15.2]),
            75: np.array([2.0, 4.0, 6.2, 8.6, 11.0]),
        },
    )


@pytest.fixture
def t_family() -> TFamily:
    return example_t_family()


@pytest.fixture
def ore(t_family: TFamily) -> OreBreakage:
    return OreBreakage(a_pct=62.0, b_t_per_kwh=0.9, t_family=t_family)


@pytest.fixture
def grid() -> psd.SizeGrid:
    return psd.sieve_series(4.0, 1e-4)


@pytest.fixture
def primary(grid: psd.SizeGrid) -> np.ndarray:
    return psd.rosin_rammler(grid, 0.6, 1.1)
