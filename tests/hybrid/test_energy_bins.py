"""Energy bins: one product per (group, bin of similar loading) instead of one per element."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.hybrid.products import CaveMaterial, ElementLoading, cave_products, loading_bins
from cavefrag.hybrid.windows import window_products

STAGES = ("cave_impact", "cave_shear", "drawpoint")
N_GROUPS = 3


@pytest.fixture
def material(cave_material: CaveMaterial) -> CaveMaterial:
    return cave_material


def spread_loading(n: int, seed: int = 5) -> tuple[ElementLoading, np.ndarray, np.ndarray]:
    """A broad continuous loading (as benchmarks/bench_comminution.py), masses and groups."""
    rng = np.random.default_rng(seed)
    loading = ElementLoading.random_spread(n, rng)
    return loading, rng.uniform(0.5, 1.5, n), rng.integers(0, N_GROUPS, n)


def passing_error_pp(a: dict[str, np.ndarray], b: dict[str, np.ndarray], stage: str = "drawpoint") -> float:
    return float(100.0 * np.max(np.abs(psd.passing(a[stage]) - psd.passing(b[stage]))))


def size_error(grid: psd.SizeGrid, a: np.ndarray, b: np.ndarray, fraction: float) -> float:
    return max(
        abs(psd.size_at_passing(grid, x, fraction) / psd.size_at_passing(grid, y, fraction) - 1.0)
        for x, y in zip(a, b, strict=True)
    )


@pytest.mark.parametrize("bins", [1, 3, 8, 64])
def test_bins_conserve_mass_in_every_group(grid, primary, material, bins):
    loading, masses, groups = spread_loading(4000)
    groups[groups == 1] = 0  # group 1 draws nothing: NaN rows and zero mass, as the exact path
    exact = window_products(grid, primary, loading, material, masses, groups, N_GROUPS)
    binned = window_products(grid, primary, loading, material, masses, groups, N_GROUPS, energy_bins=bins)
    np.testing.assert_array_equal(binned["mass_kg"], exact["mass_kg"])
    np.testing.assert_allclose(binned["mass_kg"].sum(), masses.sum(), rtol=1e-14)
    assert binned["mass_kg"][1] == 0.0
    for stage in STAGES:
        assert np.all(np.isnan(binned[stage][1])) and np.all(np.isnan(exact[stage][1]))
        drawn = binned[stage][[0, 2]]
        assert np.all(drawn >= 0.0)
        np.testing.assert_allclose(drawn.sum(axis=1), 1.0, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("bins", [1, 8, 64])
def test_equal_loadings_give_that_loadings_product_exactly(grid, primary, material, bins):
    n = 3000
    values = {
        "fall_height_m": 17.3,
        "normal_stress_pa": 1.3e6,
        "shear_strain": 3.7,
        "octahedral_stress_pa": 5.1e6,
        "void_ratio": 0.53,
    }
    loading = ElementLoading.uniform(n, **values)
    rng = np.random.default_rng(2)
    masses, groups = rng.uniform(0.1, 3.0, n), rng.integers(0, N_GROUPS, n)
    binned = window_products(grid, primary, loading, material, masses, groups, N_GROUPS, energy_bins=bins)
    exact = window_products(grid, primary, loading, material, masses, groups, N_GROUPS)
    single = cave_products(grid, primary, ElementLoading.uniform(1, **values), material)
    for stage in STAGES:
        for g in range(N_GROUPS):
            np.testing.assert_array_equal(binned[stage][g], single[stage][0])
        np.testing.assert_allclose(binned[stage], exact[stage], rtol=0.0, atol=1e-14)


def test_error_shrinks_as_bins_grow_and_eight_bins_are_within_budget(grid, primary, material):
    loading, masses, groups = spread_loading(20_000)
    exact = window_products(grid, primary, loading, material, masses, groups, N_GROUPS)
    errors = []
    for bins in (2, 8, 32, 128):
        binned = window_products(grid, primary, loading, material, masses, groups, N_GROUPS, energy_bins=bins)
        errors.append(passing_error_pp(binned, exact))
        if bins == 8:  # docs/design.md §10 budget: 2 pp at every sieve, 5 % on P50 and P80
            assert errors[-1] <= 2.0
            for fraction in (0.5, 0.8):
                assert size_error(grid, binned["drawpoint"], exact["drawpoint"], fraction) <= 0.05
    assert all(finer < coarser for coarser, finer in itertools.pairwise(errors)), errors
    assert errors[-1] < 0.2 * errors[0]


def test_too_few_bins_visibly_fail_on_a_two_population_draw(grid, primary, material):
    # half the elements barely sheared, half sheared hard (t10 near its limit A): the product at
    # the mean shear energy is far from the mean of the two products
    n = 2000
    rng = np.random.default_rng(9)
    hard = rng.uniform(size=n) < 0.5
    loading = ElementLoading(
        fall_height_m=np.full(n, 20.0),
        normal_stress_pa=np.full(n, 2.0e6),
        shear_strain=np.where(hard, 300.0, 0.5),
        octahedral_stress_pa=np.full(n, 4.0e6),
        void_ratio=np.full(n, 0.55),
    )
    masses, groups = rng.uniform(0.5, 1.5, n), rng.integers(0, N_GROUPS, n)
    exact = window_products(grid, primary, loading, material, masses, groups, N_GROUPS)
    one = window_products(grid, primary, loading, material, masses, groups, N_GROUPS, energy_bins=1)
    two = window_products(grid, primary, loading, material, masses, groups, N_GROUPS, energy_bins=2)
    assert passing_error_pp(one, exact) > 2.0  # beyond the budget
    assert passing_error_pp(two, exact) < 1e-10  # each population has one loading: exact again


def test_loading_bins_split_by_mass_and_never_split_equal_loadings():
    rng = np.random.default_rng(4)
    x = np.column_stack([rng.uniform(size=1000), np.zeros(1000), rng.uniform(size=1000)])
    masses = rng.uniform(0.5, 1.5, 1000)
    bins = loading_bins(x, masses, 16)
    assert bins.min() == 0 and bins.max() == 15
    shares = np.bincount(bins, weights=masses) / masses.sum()
    assert shares.min() > 0.5 / 16 and shares.max() < 2.0 / 16  # median splits: similar masses
    assert np.all(loading_bins(np.ones((50, 3)), np.ones(50), 8) == 0)
    two_points = np.repeat([[0.1, 0.2, 0.3], [0.4, 0.2, 0.3]], 25, axis=0)
    assert np.unique(loading_bins(two_points, np.ones(50), 8)).size == 2


@pytest.mark.parametrize("bins", [0, -3, 2.5, True])
def test_energy_bins_must_be_a_positive_integer(grid, primary, material, bins):
    loading, masses, groups = spread_loading(10)
    with pytest.raises(ValueError, match="energy_bins must be a positive integer"):
        window_products(grid, primary, loading, material, masses, groups, N_GROUPS, energy_bins=bins)
