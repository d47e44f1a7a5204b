"""Shared fixtures: a sieve grid, an ore with a JK t-family, a primary PSD."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.compression import HardinParameters
from cavefrag.comminution.t_family import TFamily
from cavefrag.hybrid.products import CaveMaterial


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


@pytest.fixture
def cave_material(ore: OreBreakage) -> CaveMaterial:
    """A cave material of the default mine's values (ξ = 0.05), for the element-product tests."""
    hardin = HardinParameters(strength_pa=3.0e7, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
    return CaveMaterial(
        ore, hardin, shear_efficiency_xi=0.05, bulk_density_kg_m3=1755.0, fractal_dimension=2.8
    )
