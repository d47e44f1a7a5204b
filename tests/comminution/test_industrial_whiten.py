"""cavefrag's crusher against an independent re-implementation of an industrial Whiten crusher.

The re-implementation follows the description of the Rio Tinto Technical Services model library's
Whiten crusher (none of its code is used): t_n at the crusher's t10 from natural cubic splines
through the t-family table in t10 (with the origin, t_n = 0 at t10 = 0); the product of a parent of
size Y (the class's geometric mean) through the knots t1 = 100 % at Y and t_n at Y/n, a natural
cubic spline in (ln size, ln passing), continued below Y/75 along its end tangent; classification
C(x) = 1 − ((K2 − x)/(K2 − K1))^K3 at the class's geometric-mean size; P = (I − C)(I − BC)⁻¹F
solved as a dense linear system (Whiten 1974). It loops over parents and sieves on purpose, so it
shares no code path with :mod:`cavefrag.comminution.breakage`.

Example (the issue's): the default config's gyratory K1 0.15 m, K2 0.35 m, K3 2.3, t10 8 %, fed a
Rosin–Rammler x50 0.6 m, n 1.1 on the default √2 sieves (5 m … 0.1 mm).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_device
from cavefrag.comminution.t_family import TFamily
from cavefrag.config import load_config

CFG = load_config(Path(__file__).resolve().parents[2] / "config" / "config.yaml")
ORE = OreBreakage.from_config(CFG["ore"])  # default conventions
GRID = psd.grid_from_config(CFG["size_classes"])
FEED = psd.rosin_rammler(GRID, 0.6, 1.1)
GYRATORY = {"type": "crusher", "name": "gyratory", "k1_m": 0.15, "k2_m": 0.35, "k3": 2.3, "t10_pct": 8.0}
KNOT_N = np.array([1.0, 2.0, 4.0, 10.0, 25.0, 50.0, 75.0])


def industrial_tn_pct(table: TFamily, t10: float) -> np.ndarray:
    """t1 … t75 (%) at ``t10``: natural cubic spline in t10 through (0, 0) and the table rows."""
    rows = np.concatenate([[0.0], table.t10_pct])
    tn = [float(CubicSpline(rows, np.concatenate([[0.0], table.tn_pct[n]]), bc_type="natural")(t10))
          for n in (2, 4, 25, 50, 75)]  # fmt: skip
    return np.array([100.0, tn[0], tn[1], t10, tn[2], tn[3], tn[4]])


def industrial_appearance(grid: psd.SizeGrid, tn_pct: np.ndarray) -> np.ndarray:
    """B from the knots t1 … t75 (%) of one t10, the same for every parent class."""
    knots = np.asarray(tn_pct, dtype=float) / 100.0
    u = np.log(KNOT_N)  # ln(Y/x) at the knots
    spline = CubicSpline(u, np.log(knots), bc_type="natural")
    end, slope = float(np.log(knots[-1])), float(spline(u[-1], 1))
    b = np.zeros((grid.n, grid.n))
    for j in range(grid.n - 1):
        y = grid.representative_m[j]
        cum = np.ones(grid.n + 1)
        cum[grid.n] = 0.0  # nothing passes size 0
        for i in range(j + 1, grid.n):
            ui = np.log(y / grid.upper_m[i])
            log_p = spline(ui) if ui <= u[-1] else end + slope * (ui - u[-1])
            cum[i] = min(np.exp(log_p), 1.0)
        b[:, j] = cum[:-1] - cum[1:]
    b[-1, -1] = 1.0  # the pan's breakage stays in the pan
    return b


def industrial_classification(grid: psd.SizeGrid, k1: float, k2: float, k3: float) -> np.ndarray:
    c = np.empty(grid.n)
    for i, x in enumerate(grid.representative_m):
        c[i] = 0.0 if x <= k1 else 1.0 if x >= k2 else 1.0 - ((k2 - x) / (k2 - k1)) ** k3
    c[-1] = 0.0
    return c


def industrial_crusher(
    grid: psd.SizeGrid, feed: np.ndarray, spec: dict, table: TFamily, tn_pct: np.ndarray | None = None
) -> np.ndarray:
    """Whiten (1974): P = (I − C)(I − BC)⁻¹ F; knots ``tn_pct`` default to :func:`industrial_tn_pct`."""
    c = np.diag(industrial_classification(grid, spec["k1_m"], spec["k2_m"], spec["k3"]))
    knots = industrial_tn_pct(table, spec["t10_pct"]) if tn_pct is None else tn_pct
    b = industrial_appearance(grid, knots)
    eye = np.eye(grid.n)
    return (eye - c) @ np.linalg.solve(eye - b @ c, feed)


def p50_mm(retained: np.ndarray) -> float:
    return 1e3 * psd.size_at_passing(GRID, retained, 0.5)


def test_classification_vectors_agree() -> None:
    crusher = build_device(GYRATORY, ORE)
    ours = crusher.classification(GRID.representative_m)
    ours[-1] = 0.0
    theirs = industrial_classification(GRID, 0.15, 0.35, 2.3)
    np.testing.assert_allclose(ours, theirs, rtol=0.0, atol=1e-15)


def test_the_reimplementation_conserves_mass_and_reproduces_the_issue_numbers() -> None:
    product = industrial_crusher(GRID, FEED, GYRATORY, ORE.t_family)
    assert abs(product.sum() - 1.0) <= 1e-12 and np.all(product >= -1e-15)
    assert p50_mm(product) == pytest.approx(110.9, abs=0.3)


T10S = [5.0, 8.0, 12.0, 20.0, 30.0, 45.0]


@pytest.mark.parametrize("t10", T10S)
def test_default_crusher_gives_the_industrial_product(t10: float) -> None:
    spec = {**GYRATORY, "t10_pct": t10}
    crusher = build_device(spec, ORE)
    ours, theirs = crusher.apply(GRID, FEED), industrial_crusher(GRID, FEED, spec, ORE.t_family)
    worst_pp = 100.0 * np.max(np.abs(psd.passing(ours) - psd.passing(theirs)))
    # what is left is t_n(t10) between table rows: PCHIP here, natural spline there (t2 at t10 = 5:
    # 19.00 against 18.45 %); today's no_t1_knot crusher misses by 0.6–9.7 pp
    assert worst_pp < 0.3
    assert p50_mm(ours) == pytest.approx(p50_mm(theirs), rel=5e-3)
    assert crusher.appearance == "t1_knot"


@pytest.mark.parametrize("t10", T10S)
def test_default_crusher_on_the_same_knots_is_the_industrial_crusher(t10: float) -> None:
    # with cavefrag's own t_n(t10) the two differ only by round-off: curve, matrix and solution agree
    spec = {**GYRATORY, "t10_pct": t10}
    ours = build_device(spec, ORE).apply(GRID, FEED)
    theirs = industrial_crusher(GRID, FEED, spec, ORE.t_family, ORE.t_family.knots_pct(t10))
    assert 100.0 * np.max(np.abs(psd.passing(ours) - psd.passing(theirs))) < 1e-9


def test_no_t1_knot_crusher_fails_the_comparison_by_the_issue_gap() -> None:
    ours = build_device({**GYRATORY, "appearance": "no_t1_knot"}, ORE).apply(GRID, FEED)
    theirs = industrial_crusher(GRID, FEED, GYRATORY, ORE.t_family)
    gap_pp = 100.0 * (psd.passing(ours) - psd.passing(theirs))
    assert p50_mm(ours) == pytest.approx(95.85, abs=0.05)  # ~15 % finer than ~110.9 mm
    assert 5.5 < gap_pp.max() < 6.5  # near 110 mm: the test tolerance above is 0.1 pp
    assert GRID.upper_m[np.argmax(gap_pp)] == pytest.approx(0.1105, abs=1e-4)
