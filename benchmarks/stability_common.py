"""Shared by the rows of ``benchmarks/stability_table.py``: a row of the table, the outcome of a run on one
line, a mass report, the CI config, the grid and primary PSD of the comminution cases, and the tiny cave."""

from __future__ import annotations

import dataclasses
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.config import load_config

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
# The rows read the tests' table of the cases they pin (tests/stability_cases.py): the repository root
# goes on the path (the benchmarks run as scripts from their folder). Every rows module imports this
# module first (third-party block before the first-party one).
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))
CI = REPO / "config" / "ci.yaml"
GRID = psd.sieve_series(4.0, 1e-4)
PRIMARY = psd.rosin_rammler(GRID, 0.6, 1.1)


@dataclass(frozen=True)
class Row:
    case: str
    method: str
    input: str
    expected: str
    observed: str
    test: str
    pattern: str  # what ``observed`` must match (checked, not written)


def outcome(run: Callable[[], str]) -> str:
    """What ``run`` returned, or the error it raised on one line (temporary paths left out)."""
    try:
        return run()
    except Exception as error:
        text = " ".join(str(error).split())
        return f"{type(error).__name__}: " + re.sub(r" \((log|screen): [^)]*\)", "", text)


def mass_report(products: np.ndarray, feed: np.ndarray) -> str:
    """Finite / mass / never coarser, for rows of products from one feed."""
    finite = bool(np.all(np.isfinite(products)))
    error = float(np.max(np.abs(products.sum(axis=-1) - 1.0)))
    coarser = float(np.max(psd.passing(feed) - psd.passing(products), initial=0.0))
    return f"finite {finite}; |mass − 1| ≤ {error:.1e}; coarser than feed by ≤ {max(coarser, 0.0):.1e}"


def ore() -> OreBreakage:
    return OreBreakage.from_config(load_config(CI)["ore"])


def tiny_cave() -> CaveSetup:
    cfg = load_config(CI)
    cfg["cave"]["sector"].update(drawpoints_x=1, drawpoints_y=1, column_height_m=40.0)
    cfg["cave"]["dem"].update(settle_s=20.0)
    cfg["mine"]["report_months"] = [0.5, 1.0]
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    return dataclasses.replace(setup, draw_months=0.01, event_steps=50)
