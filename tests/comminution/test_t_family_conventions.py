"""The two t-family appearance conventions (docs/t_family_conventions.md) and how config selects them.

``no_t1_knot``: the t4–t2 power law continued up to the parent size Y (no knot at Y).
``t1_knot``: t1 = 100 % at Y (JK-style crushers), natural cubic spline through the knots in ln–ln.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import APPEARANCE_CONVENTIONS, Appearance, appearance_matrix, break_psd
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.circuit import build_device, build_flowsheet
from cavefrag.comminution.devices import Crusher
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from cavefrag.comminution.energy import impact_specific_energy
from cavefrag.comminution.t_family import TFamily
from cavefrag.config import ConfigError, load_config, validate_config
from cavefrag.hybrid.products import CaveMaterial, cave_products, nominal_loading, specific_energies
from tests.t_family_table import example_t_family

KNOT_N = (2, 4, 10, 25, 50, 75)
TF = example_t_family()
CONFIG = Path(__file__).resolve().parents[2] / "config" / "config.yaml"


def knot_grid(y: float, eps: float) -> tuple[psd.SizeGrid, int]:
    """A grid whose class ``j`` has mean size ``y`` (sieves y(1+ε), y/(1+ε)) and sieves at every y/n."""
    sieves = [4.0, 2.0, 1.0, y * (1 + eps), y / (1 + eps), *(y / n for n in KNOT_N), 1e-3, 1e-4]
    return psd.SizeGrid(np.array(sieves)), 3


def single_parent(grid: psd.SizeGrid, j: int, t10: float, convention: str) -> np.ndarray:
    matrix = appearance_matrix(grid, np.full(grid.n, t10), TF, convention=convention)
    return break_psd(np.eye(grid.n)[j], matrix)


# --- t_n at Y/n, and what happens at Y ------------------------------------------------------------


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("t10", [1e-3, 0.5, 1.0, 5.0, 8.0, 23.7, 45.0, 80.0, 99.0])
def test_single_parent_product_passes_tn_at_y_over_n(convention: str, t10: float) -> None:
    grid, j = knot_grid(0.3, 1e-3)
    y = grid.representative_m[j]
    assert y == pytest.approx(0.3, rel=1e-15)
    product = single_parent(grid, j, t10, convention)
    assert product.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(product >= 0.0)
    expected = TF.knots_pct(t10)[1:] / 100.0  # t2, t4, t10, t25, t50, t75
    cum = psd.passing(product)
    got = [cum[list(grid.upper_m).index(y_n)] for y_n in (y / n for n in KNOT_N)]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize("t10", [0.5, 5.0, 8.0, 23.7, 45.0, 80.0])
def test_t1_knot_product_passes_100_pct_at_y(t10: float) -> None:
    # the sieve just below Y (Y/(1+ε)) passes 1 − O(ε): nothing of the product is coarser than Y
    for eps in (1e-3, 1e-5):
        grid, j = knot_grid(0.3, eps)
        passed = psd.passing(single_parent(grid, j, t10, "t1_knot"))[j + 1]
        assert 1.0 - passed < 10.0 * eps
        assert passed <= 1.0


@pytest.mark.parametrize("t10", [0.5, 5.0, 8.0, 23.7, 45.0])
def test_no_t1_knot_continues_the_t4_t2_law_up_to_y(t10: float) -> None:
    # at Y the continued power law passes t2·(t2/t4) (capped at 100 %); the rest stays in its class
    grid, j = knot_grid(0.3, 1e-9)
    t2, t4 = TF.knots_pct(t10)[1:3] / 100.0
    passed = psd.passing(single_parent(grid, j, t10, "no_t1_knot"))[j + 1]
    assert passed == pytest.approx(min(t2 * t2 / t4, 1.0), rel=1e-6)


def test_share_of_a_broken_parent_that_stays_in_its_class_on_sqrt2_sieves() -> None:
    grid, j = psd.sieve_series(5.0, 1e-4), 5
    stays = {
        c: appearance_matrix(grid, np.full(grid.n, 8.0), TF, convention=c)[j, j]
        for c in APPEARANCE_CONVENTIONS
    }
    assert stays["no_t1_knot"] == pytest.approx(0.570, abs=0.005)
    assert stays["t1_knot"] == pytest.approx(0.298, abs=0.005)


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
def test_a_zero_tn_in_the_table_means_nothing_passes_that_size(convention: str) -> None:
    # ln 0 cannot be splined: t1_knot splines a chord in its place and passes nothing from Y/75 down
    table = TFamily(TF.t10_pct, {**TF.tn_pct, 75: np.array([0.0, 4.0, 6.2, 8.6, 11.0])})
    grid, j = knot_grid(0.3, 1e-3)
    y = grid.representative_m[j]
    for t10 in (5.0, 8.0):
        matrix = appearance_matrix(grid, np.full(grid.n, t10), table, convention=convention)
        assert np.all(matrix >= 0.0) and np.allclose(matrix.sum(axis=0), 1.0, rtol=0.0, atol=1e-12)
        cum = psd.passing(matrix[:, j])
        got = [cum[list(grid.upper_m).index(y_n)] for y_n in (y / n for n in KNOT_N)]
        np.testing.assert_allclose(got, table.knots_pct(t10)[1:] / 100.0, rtol=1e-12, atol=1e-299)
        assert got[-1] <= 1e-299 and cum[-1] <= 1e-299  # no_t1_knot: 1e-300 stands for 0 in ln space


# --- the t10 → 0 limit ----------------------------------------------------------------------------


def moved_out_of_class(t10: float, convention: str) -> float:
    grid = psd.sieve_series(5.0, 1e-4)
    return 1.0 - appearance_matrix(grid, np.full(grid.n, t10), TF, convention=convention)[5, 5]


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
def test_zero_t10_breaks_nothing(convention: str) -> None:
    grid = psd.sieve_series(5.0, 1e-4)
    assert np.array_equal(
        appearance_matrix(grid, np.zeros(grid.n), TF, convention=convention), np.eye(grid.n)
    )


def test_no_t1_knot_moves_mass_in_proportion_to_t10() -> None:
    # vanishing energy moves nothing: the moved share is ∝ t10 (about 1.5·t2 on √2 sieves)
    moved = np.array([moved_out_of_class(t, "no_t1_knot") for t in (1e-3, 1e-6, 1e-9)])
    assert moved[0] < 1e-4
    assert np.log(moved[1] / moved[2]) / np.log(1e3) == pytest.approx(1.0, abs=1e-3)


def test_t1_knot_moves_mass_like_a_fractional_power_of_t10() -> None:
    # ln P(x) = Σ w_k(x) ln t_k with spline weights w; t_k ∝ t10 for t10 → 0, t1 = 100 %, so the
    # share passing the class's lower sieve is ∝ t10^(1 − w_1) with w_1 the weight of the t1 knot
    u = np.log([1.0, 2.0, 4.0, 10.0, 25.0, 50.0, 75.0])
    w_t1 = float(CubicSpline(u, np.eye(7)[0], bc_type="natural")(np.log(2.0) / 4.0))
    exponent = 1.0 - w_t1
    assert exponent == pytest.approx(0.312, abs=1e-3)
    moved = np.array([moved_out_of_class(t, "t1_knot") for t in (1e-3, 1e-6, 1e-9)])
    assert np.log(moved[1] / moved[2]) / np.log(1e3) == pytest.approx(exponent, abs=1e-3)
    assert 0.04 < moved[0] < 0.05  # 10⁻³ % still moves 4.4 % of the class (no_t1_knot: < 10⁻⁴)


# --- mass -----------------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    weights=st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8).filter(lambda v: sum(v) > 1e-3),
    t10=st.lists(st.floats(0.0, 100.0), min_size=8, max_size=8),
    convention=st.sampled_from(APPEARANCE_CONVENTIONS),
    ratio=st.floats(1.05, 4.0),
)
def test_property_mass_conserved_under_each_convention(weights, t10, convention, ratio) -> None:
    grid = psd.SizeGrid(1.0 / ratio ** np.arange(8))
    matrix = appearance_matrix(grid, np.asarray(t10), TF, convention=convention)
    assert np.all(matrix >= 0.0) and np.all(np.triu(matrix, 1) == 0.0)
    np.testing.assert_allclose(matrix.sum(axis=0), 1.0, rtol=0.0, atol=1e-12)
    feed = np.asarray(weights) / np.sum(weights)
    product = break_psd(feed, matrix)
    assert abs(product.sum() - 1.0) <= 1e-12
    assert np.all(psd.passing(product) >= psd.passing(feed) - 1e-12)


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
def test_devices_conserve_mass_under_each_convention(convention: str) -> None:
    grid = psd.sieve_series(5.0, 1e-4)
    feed = psd.rosin_rammler(grid, 0.6, 1.1)
    ore = OreBreakage(62.0, 0.9, TF)
    devices = [
        Crusher(name="c", ore=ore, k1_m=0.15, k2_m=0.35, t10_pct=t10, appearance=convention)
        for t10 in (0.5, 8.0, 60.0)
    ] + [
        TransferPoint(name="t", ore=ore, drop_height_m=h, count=3, appearance=convention) for h in (0.5, 30.0)
    ]
    for device in devices:
        out = device.apply(grid, feed)
        assert np.all(out >= 0.0) and abs(out.sum() - 1.0) <= 1e-12
    many = impact_breakage(
        grid, np.broadcast_to(feed, (5000, grid.n)), np.linspace(0, 3e3, 5000), ore, convention=convention
    )
    np.testing.assert_allclose(many.sum(axis=1), 1.0, rtol=0.0, atol=1e-12)
    for k in (0, 2047, 2048, 4999):  # the chunked, vectorised path equals one element at a time
        single = impact_breakage(grid, feed, np.linspace(0, 3e3, 5000)[k], ore, convention=convention)
        np.testing.assert_allclose(many[k], single, rtol=0.0, atol=1e-14)


# --- the choice in config and where it goes -------------------------------------------------------


def test_config_defaults_are_t1_knot_for_crushers_and_no_t1_knot_for_low_energy() -> None:
    cfg = load_config(CONFIG)
    assert cfg["ore"]["appearance"] == {"crushers": "t1_knot", "low_energy": "no_t1_knot"}
    ore = OreBreakage.from_config(cfg["ore"])
    assert ore.appearance == Appearance(crushers="t1_knot", low_energy="no_t1_knot")
    bare = {k: v for k, v in cfg["ore"].items() if k != "appearance"}
    assert OreBreakage.from_config(bare).appearance == Appearance()
    assert OreBreakage(62.0, 0.9, TF).appearance == Appearance()


def test_config_rejects_an_unknown_convention() -> None:
    raw = load_config(CONFIG)
    raw["ore"]["appearance"] = {"crushers": "t0_knot"}
    with pytest.raises(ConfigError, match=r"'ore.appearance.crushers' = 't0_knot'"):
        validate_config(raw)
    with pytest.raises(ValueError, match=r"appearance convention 'x'.*t1_knot, no_t1_knot"):
        Appearance(crushers="t1_knot", low_energy="x")


def test_flowsheet_passes_the_convention_to_each_device() -> None:
    ore = OreBreakage(62.0, 0.9, TF, appearance=Appearance(crushers="t1_knot", low_energy="no_t1_knot"))
    gyratory = {"type": "crusher", "k1_m": 0.15, "k2_m": 0.35, "t10_pct": 8.0}
    breaker = {"type": "crusher", "name": "rb", "k1_m": 0.6, "k2_m": 1.1, "t10_pct": 5.0}
    specs = [
        {"type": "grizzly", "name": "g", "d50c_m": 1.0, "alpha": 4.0, "oversize": [breaker]},
        {"type": "bin", "name": "b", "drop_height_m": 30.0},
        {**gyratory, "name": "c"},
        {**gyratory, "name": "own", "appearance": "no_t1_knot"},
        {"type": "transfer", "name": "t", "drop_height_m": 3.0},
        {"type": "stockpile", "name": "p", "drop_height_m": 20.0, "appearance": "t1_knot"},
    ]
    grizzly, ore_bin, crusher, own, transfer, pile = build_flowsheet(specs, ore)
    assert grizzly.oversize[0].appearance == "t1_knot"
    assert (crusher.appearance, own.appearance) == ("t1_knot", "no_t1_knot")
    assert (ore_bin.appearance, transfer.appearance, pile.appearance) == (
        "no_t1_knot",
        "no_t1_knot",
        "t1_knot",
    )
    assert isinstance(ore_bin, OreBin) and isinstance(pile, Stockpile)
    grid = psd.sieve_series(5.0, 1e-4)
    feed = psd.rosin_rammler(grid, 0.6, 1.1)
    assert not np.allclose(crusher.apply(grid, feed), own.apply(grid, feed), atol=1e-3)
    with pytest.raises(ValueError, match=r"screen 's': unexpected key 'appearance'"):
        build_device({"type": "screen", "name": "s", "d50c_m": 0.1, "alpha": 2, "appearance": "t1_knot"}, ore)
    with pytest.raises(ValueError, match=r"appearance convention 'pl'"):
        build_device({"type": "transfer", "name": "t", "drop_height_m": 3.0, "appearance": "pl"}, ore)


def test_cave_impact_and_shear_use_the_low_energy_convention() -> None:
    cfg = load_config(CONFIG)
    grid = psd.grid_from_config(cfg["size_classes"])
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    loading = nominal_loading(cfg["cave"])
    material = CaveMaterial.from_config(cfg)
    assert material.ore.appearance.low_energy == "no_t1_knot"
    cfg["ore"]["appearance"] = {"crushers": "t1_knot", "low_energy": "t1_knot"}
    other = CaveMaterial.from_config(cfg)
    default, knotted = (
        cave_products(grid, primary, loading, material),
        cave_products(grid, primary, loading, other),
    )
    impact_e, shear_e = (float(e[0]) for e in specific_energies(loading, material))
    assert impact_e == pytest.approx(impact_specific_energy(cfg["cave"]["air_gap_m"]))
    for ore, out in ((material.ore, default), (other.ore, knotted)):
        convention = ore.appearance.low_energy
        impact = impact_breakage(grid, primary, impact_e, ore, convention=convention)
        shear = impact_breakage(grid, impact, shear_e, ore, convention=convention)
        np.testing.assert_allclose(out["cave_impact"][0], impact, rtol=0.0, atol=1e-14)
        np.testing.assert_allclose(out["cave_shear"][0], shear, rtol=0.0, atol=1e-14)
    for stage in ("cave_impact", "cave_shear"):
        assert not np.allclose(default[stage], knotted[stage], atol=1e-3)
