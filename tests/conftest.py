"""Shared fixtures (a sieve grid, an ore with a JK t-family, a primary PSD) and the marker guard (its
programs and their markers in ``tests/program_markers.py``)."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.compression import HardinParameters
from cavefrag.comminution.t_family import TFamily
from cavefrag.hybrid.products import CaveMaterial
from tests.program_markers import PROGRAM_MARKERS, UnmarkedProgramError, program_of
from tests.t_family_table import example_t_family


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


# -- every test that starts LIGGGHTS or Snakemake carries its marker ------------------------------------

_RUNNING: list[pytest.Item] = []


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None):
    _RUNNING.append(item)  # module fixtures set up during this item count as this item's
    yield
    _RUNNING.pop()


@pytest.fixture(autouse=True, scope="session")
def programs_need_their_markers():
    """Refuse to start LIGGGHTS, MPI or Snakemake from a test that lacks the marker for it."""
    original = subprocess.Popen.__init__

    def checked(self, args, *rest, **kwargs):
        marker = PROGRAM_MARKERS.get(program_of(args))
        item = _RUNNING[-1] if _RUNNING else None
        if marker and item is not None and item.get_closest_marker(marker) is None:
            raise UnmarkedProgramError(
                f"{item.nodeid} starts {program_of(args)} without @pytest.mark.{marker}"
            )
        original(self, args, *rest, **kwargs)

    subprocess.Popen.__init__ = checked
    yield
    subprocess.Popen.__init__ = original
