"""The drawn elements' (window, bin) pairs of the sampled model: each pair's share of its window's
mass, its loading inside its members' range, one pair per element without bins, an empty window
refused, and the nominal quick look's one path per window."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.config import validate_config
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.studies.uncertainty.element_pairs import DrawnElements, pair_loading
from tests.studies.mines import WINDOWS, broad_elements, default_mine


@pytest.fixture(scope="module")
def material() -> CaveMaterial:
    cfg = validate_config(default_mine())
    return CaveMaterial.from_config(cfg, xi=cfg["cave"]["shear_efficiency_xi"])


@pytest.fixture(scope="module")
def elements() -> DrawnElements:
    """200 elements of a broad loading with their own fall heights, in two windows."""
    drawn = broad_elements(20.0, 200, seed=3)
    heights = np.random.default_rng(4).uniform(5.0, 40.0, 200)
    loading = type(drawn.loading)(**{**drawn.loading.__dict__, "fall_height_m": heights})
    return DrawnElements(loading, drawn.masses_kg, drawn.window, drawn.window_labels)


def window_mass(elements: DrawnElements) -> np.ndarray:
    return np.bincount(elements.window, weights=elements.masses_kg, minlength=len(WINDOWS))


def test_without_bins_every_element_is_its_own_pair(elements, material):
    loaded = pair_loading(elements, material, None)
    assert loaded.count == elements.masses_kg.size
    np.testing.assert_array_equal(loaded.fall_height_m, elements.loading.fall_height_m)
    np.testing.assert_allclose(loaded.weight, elements.masses_kg / window_mass(elements)[elements.window])


@pytest.mark.parametrize("bins", [4, 16])
def test_binned_pairs_share_their_window_and_stay_in_their_members_range(elements, material, bins):
    loaded = pair_loading(elements, material, bins)
    assert len(WINDOWS) < loaded.count < elements.masses_kg.size
    np.testing.assert_allclose(np.bincount(loaded.pairs.group, weights=loaded.weight), 1.0, rtol=1e-12)
    member = loaded.pairs.member
    np.testing.assert_array_equal(loaded.pairs.group[member], elements.window)
    heights = elements.loading.fall_height_m
    low = np.full(loaded.count, np.inf)
    high = np.full(loaded.count, -np.inf)
    np.minimum.at(low, member, heights)
    np.maximum.at(high, member, heights)
    assert np.all((low <= loaded.fall_height_m) & (loaded.fall_height_m <= high))


def test_a_window_without_drawn_mass_is_refused(elements, material):
    early = DrawnElements(elements.loading, elements.masses_kg, np.zeros_like(elements.window), WINDOWS)
    with pytest.raises(ValueError, match=r"^no drawn mass in the reporting windows \['06-12mo'\]$"):
        pair_loading(early, material, None)


def test_the_nominal_path_is_one_unit_mass_element_per_window(elements):
    one = type(elements.loading)(**{k: v[:1] for k, v in elements.loading.__dict__.items()})
    nominal = DrawnElements.nominal(one, WINDOWS)
    assert nominal.window.tolist() == [0, 1] and nominal.masses_kg.tolist() == [1.0, 1.0]
    np.testing.assert_array_equal(nominal.loading.fall_height_m, np.repeat(one.fall_height_m, 2))
