"""Shared fixtures (a sieve grid, an ore with a JK t-family, a primary PSD) and the marker guard."""

from __future__ import annotations

import subprocess
from pathlib import Path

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


# -- every test that starts LIGGGHTS or Snakemake carries its marker ------------------------------------

PROGRAM_MARKERS = {"liggghts": "liggghts", "mpirun": "liggghts", "srun": "liggghts", "snakemake": "workflow"}
"""A program a test may start only under the marker that ``make test-fast`` leaves out."""
_RUNNING: list[pytest.Item] = []


class UnmarkedProgramError(RuntimeError):
    """A test without the marker its program needs started that program."""


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None):
    _RUNNING.append(item)  # module fixtures set up during this item count as this item's
    yield
    _RUNNING.pop()


WRAPPERS = frozenset({"stdbuf", "env", "nice", "timeout", "time"})
"""Programs that start another one named later on their command line (``stdbuf -oL liggghts …``)."""


def program_of(args: object) -> str:
    """The program a Popen argument list starts, past wrappers (:data:`WRAPPERS`, their options and
    ``NAME=value`` words and a timeout's duration); ``python -m snakemake`` counts as snakemake."""
    words = args.split() if isinstance(args, str) else [str(a) for a in args]  # type: ignore[union-attr]
    while words and Path(words[0]).name in WRAPPERS:
        words = words[1:]
        while words and (words[0].startswith("-") or "=" in words[0] or words[0][:1].isdigit()):
            words = words[1:]
    if len(words) >= 3 and words[1] == "-m":
        return words[2]
    return Path(words[0]).name if words else ""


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
