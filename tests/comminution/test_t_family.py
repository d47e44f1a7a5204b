"""The t-family table: t_n against t10, and what it refuses (cavefrag.comminution.t_family)."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import (
    APPEARANCE_CONVENTIONS,
    appearance_matrix,
    break_psd,
    product_passing,
)
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.t_family import TFamily
from tests.comminution.builders import BATCH_GRID, BATCH_ORE, BATCH_ORE_SK, BATCH_PRIMARY, BATCH_T_FAMILY
from tests.t_family_table import example_t_family


def test_t_family_passes_through_table_and_origin(t_family):
    knots = t_family.knots_pct(np.array([0.0, 10.0, 20.0, 50.0]))
    assert np.all(knots[0, 1:] == 0.0)
    assert np.allclose(knots[1], [100.0, 35.0, 21.0, 10.0, 4.8, 2.7, 2.0])
    assert np.allclose(knots[3], [100.0, 94.0, 77.0, 50.0, 26.0, 15.2, 11.0])
    fine = t_family.knots_pct(np.linspace(0.0, 100.0, 401))
    assert np.all(np.diff(fine, axis=0) >= -1e-12)  # monotone in t10
    assert np.all(np.diff(fine, axis=1) <= 1e-12)  # monotone across sizes


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({2: [35.0, 30.0, 76.0, 87.0, 94.0]}, "t2 is not monotone"),
        ({25: [12.0, 9.8, 15.0, 20.5, 26.0]}, "t25 is not monotone"),
        ({4: [5.0, 38.0, 53.0, 66.0, 77.0]}, "not monotone across sizes"),
        ({75: [2.0, 4.0, 6.2, 8.6, 120.0]}, r"must lie in \[0, 100\]"),
    ],
)
def test_t_family_rejects_non_monotone_tables(changes, message):
    table = example_t_family()
    columns = {n: table.tn_pct[n] for n in table.tn_pct} | {n: np.array(v) for n, v in changes.items()}
    with pytest.raises(ValueError, match=message):
        TFamily(table.t10_pct, columns)


def test_t_family_rejects_unsorted_t10():
    table = example_t_family()
    with pytest.raises(ValueError, match="t10 must be strictly increasing"):
        TFamily(table.t10_pct[::-1], dict(table.tn_pct))


# --- the t-family scale --------------------------------------------------------------------------


def test_scale_one_is_the_table_bit_for_bit() -> None:
    t10 = np.linspace(0.0, 100.0, 401)
    today = BATCH_T_FAMILY.knots_pct(t10)
    for family in (
        TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=1.0),
        TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=1),
        BATCH_ORE.with_values(t_family_scale=1.0).t_family,
    ):
        assert family.scale == 1.0
        np.testing.assert_array_equal(family.knots_pct(t10), today)
    ones = TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=np.ones(7))
    np.testing.assert_array_equal(
        ones.knots_pct(np.broadcast_to(t10, (7, t10.size))), np.broadcast_to(today, (7, *today.shape))
    )
    feeds = np.broadcast_to(BATCH_PRIMARY, (7, BATCH_GRID.n))
    for convention in APPEARANCE_CONVENTIONS:
        t10_row = np.full(BATCH_GRID.n, 8.0)
        reference = appearance_matrix(BATCH_GRID, t10_row, BATCH_T_FAMILY, convention=convention)
        np.testing.assert_array_equal(
            appearance_matrix(
                BATCH_GRID, np.broadcast_to(t10_row, (7, BATCH_GRID.n)), ones, convention=convention
            ),
            np.broadcast_to(reference, (7, BATCH_GRID.n, BATCH_GRID.n)),
        )
        for ore in (BATCH_ORE, BATCH_ORE_SK):
            reference = impact_breakage(BATCH_GRID, BATCH_PRIMARY, 500.0, ore, convention=convention)
            batch = impact_breakage(
                BATCH_GRID, feeds, 500.0, ore.with_values(t_family_scale=np.ones(7)), convention=convention
            )
            np.testing.assert_array_equal(batch, np.broadcast_to(reference, feeds.shape))


def test_scale_is_read_from_config_and_defaults_to_one() -> None:
    table = {
        "t10": BATCH_T_FAMILY.t10_pct.tolist(),
        **{f"t{n}": BATCH_T_FAMILY.tn_pct[n].tolist() for n in BATCH_T_FAMILY.tn_pct},
    }
    ore = {"a_pct": 62.0, "b_t_per_kwh": 0.9, "t_family": table}
    assert OreBreakage.from_config(ore).t_family.scale == 1.0
    scaled = OreBreakage.from_config({**ore, "t_family": {**table, "scale": 1.5}})
    assert scaled.t_family.scale == 1.5
    t10 = np.array([5.0, 20.0])
    np.testing.assert_array_equal(
        scaled.t_family.knots_pct(t10),
        TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, 1.5).knots_pct(t10),
    )


def test_scale_widens_the_product_around_t10_and_keeps_t10() -> None:
    t10 = np.array([2.0, 10.0, 25.0, 45.0])
    base = BATCH_T_FAMILY.knots_pct(t10)  # columns: t1, t2, t4, t10, t25, t50, t75
    wide = TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=2.0).knots_pct(t10)
    narrow = TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=0.5).knots_pct(t10)
    np.testing.assert_array_equal(wide[:, 3], t10)
    np.testing.assert_array_equal(narrow[:, 3], t10)
    assert np.all(wide[:, 1] > base[:, 1]) and np.all(wide[:, 6] < base[:, 6])  # t2 finer, t75 coarser
    assert np.all(narrow[:, 1] < base[:, 1]) and np.all(narrow[:, 6] > base[:, 6])
    # the transform itself: t_n' = t10 (t_n / t10)^s, clipped to 100 %
    expected_t75 = t10 * (base[:, 6] / t10) ** 2.0
    np.testing.assert_allclose(wide[:, 6], expected_t75, rtol=1e-14)
    np.testing.assert_allclose(wide[:, 1], np.minimum(t10 * (base[:, 1] / t10) ** 2.0, 100.0), rtol=1e-14)
    assert np.all(np.diff(wide, axis=1) <= 0.0)  # still monotone across sizes
    # t10 = 0 is no breakage whatever s
    for s in (0.2, 1.0, 5.0):
        family = TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=s)
        np.testing.assert_array_equal(family.knots_pct(0.0), [100.0, 0, 0, 0, 0, 0, 0])
        for convention in APPEARANCE_CONVENTIONS:
            np.testing.assert_array_equal(
                appearance_matrix(BATCH_GRID, np.zeros(BATCH_GRID.n), family, convention=convention),
                np.eye(BATCH_GRID.n),
            )


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("t10", [1.0, 8.0, 15.0])  # with s = 1.5 t2' stays below 100 %
def test_scaled_product_passes_y_over_10_with_t10_and_is_wider(convention: str, t10: float) -> None:
    # a grid with sieves at Y/2, Y/10 and Y/75 of the parent class reads the knots off the product
    parent = 3
    y = BATCH_GRID.representative_m[parent]
    grid = psd.SizeGrid(np.sort(np.concatenate([BATCH_GRID.upper_m, y / np.array([2.0, 10.0, 75.0])]))[::-1])
    assert grid.representative_m[parent] == y
    feed = np.eye(grid.n)[parent]
    passing = {}
    for s in (1.0, 1.5):
        family = TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=s)
        product = break_psd(
            feed, appearance_matrix(grid, np.full(grid.n, t10), family, convention=convention)
        )
        assert product.sum() == pytest.approx(1.0, abs=1e-12)
        assert psd.passing_at(grid, product, y / 10.0) == pytest.approx(t10 / 100.0, abs=1e-12)
        passing[s] = psd.passing_at(grid, product, y / np.array([2.0, 75.0]))
        np.testing.assert_allclose(
            passing[s], family.knots_pct(t10)[[1, 6]] / 100.0, rtol=1e-12
        )  # t2 and t75 of the scaled family
    assert passing[1.5][0] > passing[1.0][0]  # t2 finer
    assert passing[1.5][1] < passing[1.0][1]  # t75 coarser
    # product_passing is the same curve
    cum = product_passing(
        grid,
        np.full(grid.n, t10),
        TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=1.5),
        convention=convention,
    )
    sieve = int(np.flatnonzero(grid.upper_m == y / 10.0)[0])
    assert cum[sieve, parent] == pytest.approx(t10 / 100.0, abs=1e-12)


def test_bad_t_family_scales_are_refused_naming_the_key() -> None:
    with pytest.raises(ValueError, match=r"t_family\.scale must be finite and > 0, got 0\.0$"):
        TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=0.0)
    with pytest.raises(ValueError, match=r"t_family\.scale must be finite and > 0, got -1\.0 at index 1"):
        BATCH_ORE.with_values(t_family_scale=np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match=r"t_family\.scale must be finite and > 0, got nan"):
        TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=np.array([[1.0], [np.nan]]))
