"""An ore's impact breakage: OreBreakage and impact_breakage (cavefrag.comminution.breakage)."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import appearance_matrix
from cavefrag.comminution.breakage import OreBreakage, impact_breakage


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
    ("a", "b", "message"), [(101.0, 1.0, "A .* must be in"), (50.0, 0.0, "b must be finite and > 0")]
)
def test_ore_rejects_bad_a_b(t_family, a, b, message):
    with pytest.raises(ValueError, match=message):
        OreBreakage(a, b, t_family)
