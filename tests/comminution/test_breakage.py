"""JK t10 (eq. 2), Shi–Kojovic, the t-family and the appearance matrix B."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import APPEARANCE_CONVENTIONS, appearance_matrix, break_psd
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.energy import J_PER_KG_PER_KWH_PER_T
from cavefrag.comminution.t10 import t10_jk_pct, t10_shi_kojovic_pct
from cavefrag.comminution.t_family import TFamily
from tests.conftest import example_t_family


def test_t10_limits_zero_energy_and_saturation():
    assert t10_jk_pct(0.0, 62.0, 0.9) == 0.0
    assert t10_jk_pct(1e-9, 62.0, 0.9) == pytest.approx(62.0 * 0.9 * 1e-9 / 3600.0, rel=1e-6)
    assert t10_jk_pct(1e9, 62.0, 0.9) == pytest.approx(62.0, abs=1e-12)
    energies = np.linspace(0.0, 1e5, 50)
    assert np.all(np.diff(t10_jk_pct(energies, 62.0, 0.9)) > 0.0)


def test_t10_uses_kwh_per_t_for_b():
    # 1 kWh/t = 3600 J/kg; b·Ecs = 1 at Ecs = 1/b kWh/t
    b = 0.8
    assert t10_jk_pct(J_PER_KG_PER_KWH_PER_T / b, 50.0, b) == pytest.approx(50.0 * (1 - np.exp(-1.0)))


def test_shi_kojovic_reduces_to_jk_with_b_equal_fmat_x():
    f_mat, size = 0.02, 0.05  # kg/(J·m), m
    energies = np.array([10.0, 100.0, 1000.0])
    b_t_per_kwh = f_mat * size * J_PER_KG_PER_KWH_PER_T
    assert np.allclose(
        t10_shi_kojovic_pct(energies, size, 60.0, f_mat),
        t10_jk_pct(energies, 60.0, b_t_per_kwh),
        rtol=1e-12,
    )
    # bigger particles break more at the same specific energy, nothing below E_min
    t10_sizes = t10_shi_kojovic_pct(100.0, np.array([0.01, 0.1, 1.0]), 60.0, f_mat)
    assert np.all(np.diff(t10_sizes) > 0.0)
    assert t10_shi_kojovic_pct(50.0, 0.1, 60.0, f_mat, e_min_j_per_kg=60.0) == 0.0


def test_t_family_passes_through_table_and_origin(t_family):
    knots = t_family.knots_pct(np.array([0.0, 10.0, 20.0, 50.0]))
    assert np.all(knots[0, 1:] == 0.0)
    assert np.allclose(knots[1], [100.0, 35.0, 21.0, 10.0, 4.8, 2.7, 2.0])
    assert np.allclose(knots[3], [100.0, 94.0, 77.0, 50.0, 26.0, 15.2, 11.0])
    fine = t_family.knots_pct(np.linspace(0.0, 100.0, 401))
    assert np.all(np.diff(fine, axis=0) >= -1e-12)  # monotone in t10
    assert np.all(np.diff(fine, axis=1) <= 1e-12)  # monotone across sizes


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


def test_default_convention_of_the_low_level_functions_is_no_t1_knot(grid, t_family, primary, ore):
    t10 = np.full(grid.n, 8.0)
    default = appearance_matrix(grid, t10, t_family)
    assert np.array_equal(default, appearance_matrix(grid, t10, t_family, convention="no_t1_knot"))
    assert not np.allclose(default, appearance_matrix(grid, t10, t_family, convention="t1_knot"))
    # impact breakage is a low-energy event: it takes the ore's appearance.low_energy
    assert ore.appearance.low_energy == "no_t1_knot"
    np.testing.assert_array_equal(
        impact_breakage(grid, primary, 300.0, ore),
        impact_breakage(grid, primary, 300.0, ore, convention="no_t1_knot"),
    )
    with pytest.raises(ValueError, match="appearance convention 'spline' is not one of t1_knot, no_t1_knot"):
        appearance_matrix(grid, t10, t_family, convention="spline")


def test_more_energy_gives_finer_product(grid, primary, ore):
    products = impact_breakage(
        grid, np.broadcast_to(primary, (4, grid.n)), np.array([0.0, 50.0, 500.0, 5000.0]), ore
    )
    assert np.array_equal(products[0], primary)
    cum = psd.passing(products)
    assert np.all(np.diff(cum, axis=0) >= -1e-12)
    p80 = [psd.size_at_passing(grid, p, 0.8) for p in products]
    assert p80[0] > p80[1] > p80[2] > p80[3]


def test_vectorised_breakage_matches_single_elements(grid, primary, ore):
    rng = np.random.default_rng(1)
    energies = rng.uniform(0.0, 2000.0, 5000)  # crosses the internal chunk boundary
    products = impact_breakage(grid, np.broadcast_to(primary, (energies.size, grid.n)), energies, ore)
    for k in (0, 2047, 2048, 4999):
        single = impact_breakage(grid, primary, energies[k], ore)
        assert np.allclose(products[k], single, rtol=0.0, atol=1e-14)
    assert np.allclose(products.sum(axis=1), 1.0, atol=1e-12)


def test_size_effect_breaks_coarse_classes_more(grid, t_family):
    ore = OreBreakage(60.0, 1.0, t_family, f_mat_kg_per_j_m=0.01)
    t10 = ore.t10_pct(200.0, grid.representative_m)
    assert np.all(np.diff(t10) < 0.0)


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


@pytest.mark.parametrize(
    ("a", "b", "message"), [(101.0, 1.0, "A .* must be in"), (50.0, 0.0, "b must be finite and > 0")]
)
def test_ore_rejects_bad_a_b(t_family, a, b, message):
    with pytest.raises(ValueError, match=message):
        OreBreakage(a, b, t_family)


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
