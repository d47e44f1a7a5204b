"""An ore's impact breakage: OreBreakage and impact_breakage (cavefrag.comminution.breakage)."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import APPEARANCE_CONVENTIONS, appearance_matrix, break_psd
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from tests.comminution.builders import (
    BATCH_GRID,
    BATCH_ORE,
    BATCH_ORE_SK,
    BATCH_T_FAMILY,
    ROUND_OFF,
    STABILITY_GRID,
    STABILITY_PRIMARY,
    assert_finite_psd,
    assert_rows_conserve_mass,
    random_feeds,
    row,
    strict,
)
from tests.stability_cases import IMPACT_EXTREMES
from tests.t_family_table import example_t_family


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


# --- batches -------------------------------------------------------------------------------------


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("ore", [BATCH_ORE, BATCH_ORE_SK], ids=["no_size_effect", "shi_kojovic"])
def test_impact_breakage_batch_equals_loop_of_scalar_ores(ore: OreBreakage, convention: str) -> None:
    rng = np.random.default_rng(11)
    rows = 2100  # crosses the internal chunk boundary (2048 elements)
    params = {
        "a_pct": rng.uniform(40.0, 90.0, rows),
        "b_t_per_kwh": rng.uniform(0.3, 2.5, rows),
        "t_family_scale": rng.uniform(0.3, 3.0, rows),
    }
    params["t_family_scale"][::5] = 1.0  # rows on the table itself mixed in
    feeds = random_feeds(rng, rows)
    energy = rng.uniform(0.0, 3000.0, rows)
    energy[3] = 0.0
    batch = impact_breakage(BATCH_GRID, feeds, energy, ore.with_values(**params), convention=convention)
    assert batch.shape == feeds.shape
    assert_rows_conserve_mass(batch, feeds)
    for k in [*range(0, rows, 41), 3, 2047, 2048, rows - 1]:
        single = impact_breakage(
            BATCH_GRID, feeds[k], energy[k], ore.with_values(**row(params, k)), convention=convention
        )
        np.testing.assert_array_equal(batch[k], single)


def test_impact_breakage_broadcasts_parameters_over_leading_axes() -> None:
    # PSDs (3, 4, n), A per column (4,), b per row (3, 1), one scale, one energy per element
    rng = np.random.default_rng(2)
    feeds = random_feeds(rng, 12).reshape(3, 4, BATCH_GRID.n)
    a = np.array([40.0, 55.0, 70.0, 85.0])
    b = np.array([[0.5], [1.0], [2.0]])
    energy = rng.uniform(10.0, 2000.0, (3, 4))
    batch = impact_breakage(
        BATCH_GRID, feeds, energy, BATCH_ORE.with_values(a_pct=a, b_t_per_kwh=b, t_family_scale=1.7)
    )
    for i in range(3):
        for j in range(4):
            ore = BATCH_ORE.with_values(a_pct=a[j], b_t_per_kwh=b[i, 0], t_family_scale=1.7)
            np.testing.assert_array_equal(
                batch[i, j], impact_breakage(BATCH_GRID, feeds[i, j], energy[i, j], ore)
            )
    with pytest.raises(ValueError, match=r"ore a_pct of shape \(5,\) does not broadcast"):
        impact_breakage(BATCH_GRID, feeds, energy, BATCH_ORE.with_values(a_pct=np.full(5, 60.0)))


def test_bad_ore_parameter_arrays_are_refused_naming_the_key() -> None:
    with pytest.raises(ValueError, match=r"A \(t10 limit, %\) must be in \(0, 100\], got nan at index 1"):
        BATCH_ORE.with_values(a_pct=np.array([60.0, np.nan, 70.0]))
    with pytest.raises(ValueError, match=r"b must be finite and > 0, got -0\.5 at index 2"):
        BATCH_ORE.with_values(b_t_per_kwh=np.array([0.9, 1.0, -0.5]))
    with pytest.raises(ValueError, match=r"b must be finite and > 0, got inf at index 0"):
        OreBreakage(62.0, np.array([np.inf, 1.0]), BATCH_T_FAMILY)
    with pytest.raises(ValueError, match="ore parameter arrays do not broadcast together"):
        BATCH_ORE.with_values(a_pct=np.full(3, 60.0), b_t_per_kwh=np.ones(4))


# --- stability: t10 at saturation and at zero energy ---------------------------------------------


ENERGIES_J_PER_KG = np.array([0.0, 1e-300, 1e-12, 1.0, 10.0, 1e2, 1e3, 1e4, 1e5, 1e6, 1e9, 1e300, np.inf])


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("size_effect", [None, 0.01], ids=IMPACT_EXTREMES.ids(0))
def test_impact_breakage_from_zero_to_infinite_energy_is_finite_conserving_and_monotone(
    convention, size_effect
):
    ore = OreBreakage(62.0, 0.9, example_t_family(), f_mat_kg_per_j_m=size_effect)
    feed = np.broadcast_to(STABILITY_PRIMARY, (ENERGIES_J_PER_KG.size, STABILITY_GRID.n))
    with strict():
        products = impact_breakage(STABILITY_GRID, feed, ENERGIES_J_PER_KG, ore, convention=convention)
    assert_finite_psd(products, STABILITY_PRIMARY)
    np.testing.assert_array_equal(products[0], STABILITY_PRIMARY)  # E = 0 breaks nothing
    np.testing.assert_allclose(products[1], STABILITY_PRIMARY, rtol=0.0, atol=1e-15)  # E → 0 is continuous
    assert np.all(np.diff(psd.passing(products), axis=0) >= -ROUND_OFF)  # more energy, never coarser
    saturated = break_psd(
        STABILITY_PRIMARY,
        appearance_matrix(
            STABILITY_GRID, np.full(STABILITY_GRID.n, 62.0), ore.t_family, convention=convention
        ),
    )
    np.testing.assert_allclose(products[-1], saturated, rtol=0.0, atol=ROUND_OFF)  # t10 → A
    np.testing.assert_array_equal(products[-2], products[-1])
