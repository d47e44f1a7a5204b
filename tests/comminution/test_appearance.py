"""The appearance matrix B under each convention (cavefrag.comminution.appearance)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import APPEARANCE_CONVENTIONS, appearance_matrix, break_psd
from cavefrag.comminution.t_family import TFamily
from tests.comminution.builders import BATCH_GRID, BATCH_T_FAMILY
from tests.t_family_table import example_t_family


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("t10", [0.5, 5.0, 10.0, 23.7, 45.0, 80.0])
def test_single_class_product_has_requested_t10(t_family, t10, convention):
    # a grid with a sieve at Y/10 of the parent class reads t10 off the discrete product exactly
    base = psd.sieve_series(1.0, 1e-4)
    parent = 3
    y = base.representative_m[parent]
    grid = psd.SizeGrid(np.sort(np.append(base.upper_m, y / 10.0))[::-1])
    assert grid.representative_m[parent] == y
    feed = np.zeros(grid.n)
    feed[parent] = 1.0
    matrix = appearance_matrix(grid, np.full(grid.n, t10), t_family, convention=convention)
    product = break_psd(feed, matrix)
    assert product.sum() == pytest.approx(1.0, abs=1e-12)
    assert psd.passing_at(grid, product, y / 10.0) == pytest.approx(t10 / 100.0, abs=1e-6)
    # on the plain √2 grid the log-interpolated t10 is close (discretisation only)
    b_plain = appearance_matrix(base, np.full(base.n, t10), t_family, convention=convention)
    plain = break_psd(np.eye(base.n)[parent], b_plain)
    assert psd.passing_at(base, plain, y / 10.0) == pytest.approx(t10 / 100.0, rel=0.1)


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
def test_appearance_matrix_columns_and_limits(grid, t_family, convention):
    for t10 in (0.0, 1e-3, 10.0, 40.0, 100.0):
        matrix = appearance_matrix(grid, np.full(grid.n, t10), t_family, convention=convention)
        assert np.allclose(matrix.sum(axis=0), 1.0, rtol=0.0, atol=1e-12)
        assert np.all(matrix >= 0.0)
        assert np.all(np.triu(matrix, 1) == 0.0)  # nothing gets coarser
    zero = appearance_matrix(grid, np.zeros(grid.n), t_family, convention=convention)
    assert np.array_equal(zero, np.eye(grid.n))
    matrix = appearance_matrix(grid, np.full(grid.n, 100.0), t_family, convention=convention)
    assert np.allclose(matrix[-1], 1.0)  # t10 = 100 % saturates every t_n: all mass to the pan


@settings(max_examples=60, deadline=None)
@given(
    weights=st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8).filter(lambda v: sum(v) > 1e-3),
    t10=st.lists(st.floats(0.0, 100.0), min_size=8, max_size=8),
    convention=st.sampled_from(APPEARANCE_CONVENTIONS),
)
def test_property_breakage_conserves_mass_and_never_coarsens(weights, t10, convention):
    grid = psd.sieve_series(1.0, 1.0 / 2**3.5)
    assert grid.n == 8
    feed = np.asarray(weights) / np.sum(weights)
    matrix = appearance_matrix(grid, np.asarray(t10), example_t_family(), convention=convention)
    product = break_psd(feed, matrix)
    assert np.all(product >= 0.0)
    assert product.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(psd.passing(product) >= psd.passing(feed) - 1e-12)


# --- batches -------------------------------------------------------------------------------------


def test_appearance_matrix_with_array_scale_equals_loop() -> None:
    rng = np.random.default_rng(5)
    rows = 9
    scale = rng.uniform(0.3, 4.0, rows)
    scale[2] = 1.0
    batch_family = TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=scale)
    one_t10 = np.repeat(rng.uniform(0.5, 60.0, (rows, 1)), BATCH_GRID.n, axis=1)  # a crusher: one t10 per row
    per_class = rng.uniform(0.0, 60.0, (rows, BATCH_GRID.n))  # a t10 per parent class (size effect)
    for convention in APPEARANCE_CONVENTIONS:
        for t10 in (one_t10, per_class):
            batch = appearance_matrix(BATCH_GRID, t10, batch_family, convention=convention)
            for k in range(rows):
                single_family = TFamily(BATCH_T_FAMILY.t10_pct, BATCH_T_FAMILY.tn_pct, scale=float(scale[k]))
                expected = appearance_matrix(BATCH_GRID, t10[k], single_family, convention=convention)
                np.testing.assert_array_equal(batch[k], expected)
            np.testing.assert_allclose(batch.sum(axis=-2), 1.0, rtol=0.0, atol=1e-12)
    with pytest.raises(ValueError, match=r"t_family.scale of shape \(9,\) does not broadcast"):
        appearance_matrix(BATCH_GRID, one_t10[0], batch_family)
