"""Batches of parameter sets through the JK breakage and the handling circuit, and the t-family scale.

A batch result must be, bit for bit, the loop over its rows with each row's scalar parameters
(``assert_array_equal``, not a tolerance): an uncertainty study pushes S sampled parameter sets
through in one call and must get what S deterministic runs would give. The t-family scale s
(t_n' = t10 (t_n / t10)^s, this project's parametrisation of the t-family's uncertainty) must leave
the table untouched at s = 1, keep t10 and widen the product curve around it for s > 1.
"""

from __future__ import annotations

import copy
from typing import Any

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
from cavefrag.comminution.circuit import build_flowsheet, run_flowsheet
from cavefrag.comminution.devices import Crusher, Screen
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from cavefrag.comminution.t_family import TFamily
from tests.conftest import example_t_family

GRID = psd.sieve_series(5.0, 1e-4)
PRIMARY = psd.rosin_rammler(GRID, 0.6, 1.1)
TF = example_t_family()
ORE = OreBreakage(62.0, 0.9, TF)
ORE_SK = OreBreakage(62.0, 0.9, TF, f_mat_kg_per_j_m=0.01)

# the default mine's circuit (config/config.yaml)
CIRCUIT = [
    {
        "type": "grizzly",
        "name": "grizzly",
        "d50c_m": 1.0,
        "alpha": 4.0,
        "bypass": 0.02,
        "oversize": [
            {"type": "crusher", "name": "rock_breaker", "k1_m": 0.6, "k2_m": 1.1, "k3": 2.3, "t10_pct": 5.0}
        ],
    },
    {"type": "bin", "name": "ore_pass", "drop_height_m": 30.0},
    {"type": "crusher", "name": "gyratory", "k1_m": 0.15, "k2_m": 0.35, "k3": 2.3, "t10_pct": 8.0},
    {"type": "transfer", "name": "conveyors", "drop_height_m": 3.0, "count": 5},
    {"type": "stockpile", "name": "stockpile", "drop_height_m": 20.0},
]


def random_feeds(rng: np.random.Generator, rows: int) -> np.ndarray:
    """Broad, varied PSDs: Rosin–Rammler of random median and spread."""
    x50 = rng.uniform(0.05, 1.5, rows)
    spread = rng.uniform(0.6, 2.0, rows)
    return np.array([psd.rosin_rammler(GRID, m, n) for m, n in zip(x50, spread, strict=True)])


def row(values: dict[str, np.ndarray], k: int) -> dict[str, float]:
    return {key: float(v[k]) for key, v in values.items()}


def assert_rows_conserve_mass(products: np.ndarray, feeds: np.ndarray) -> None:
    assert np.all(products >= 0.0)
    np.testing.assert_allclose(products.sum(axis=-1), feeds.sum(axis=-1), rtol=0.0, atol=1e-12)


# --- JK impact breakage ----------------------------------------------------------------------------


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("ore", [ORE, ORE_SK], ids=["no_size_effect", "shi_kojovic"])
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
    batch = impact_breakage(GRID, feeds, energy, ore.with_values(**params), convention=convention)
    assert batch.shape == feeds.shape
    assert_rows_conserve_mass(batch, feeds)
    for k in [*range(0, rows, 41), 3, 2047, 2048, rows - 1]:
        single = impact_breakage(
            GRID, feeds[k], energy[k], ore.with_values(**row(params, k)), convention=convention
        )
        np.testing.assert_array_equal(batch[k], single)


def test_impact_breakage_broadcasts_parameters_over_leading_axes() -> None:
    # PSDs (3, 4, n), A per column (4,), b per row (3, 1), one scale, one energy per element
    rng = np.random.default_rng(2)
    feeds = random_feeds(rng, 12).reshape(3, 4, GRID.n)
    a = np.array([40.0, 55.0, 70.0, 85.0])
    b = np.array([[0.5], [1.0], [2.0]])
    energy = rng.uniform(10.0, 2000.0, (3, 4))
    batch = impact_breakage(GRID, feeds, energy, ORE.with_values(a_pct=a, b_t_per_kwh=b, t_family_scale=1.7))
    for i in range(3):
        for j in range(4):
            ore = ORE.with_values(a_pct=a[j], b_t_per_kwh=b[i, 0], t_family_scale=1.7)
            np.testing.assert_array_equal(batch[i, j], impact_breakage(GRID, feeds[i, j], energy[i, j], ore))
    with pytest.raises(ValueError, match=r"ore a_pct of shape \(5,\) does not broadcast"):
        impact_breakage(GRID, feeds, energy, ORE.with_values(a_pct=np.full(5, 60.0)))


def test_appearance_matrix_with_array_scale_equals_loop() -> None:
    rng = np.random.default_rng(5)
    rows = 9
    scale = rng.uniform(0.3, 4.0, rows)
    scale[2] = 1.0
    batch_family = TFamily(TF.t10_pct, TF.tn_pct, scale=scale)
    one_t10 = np.repeat(rng.uniform(0.5, 60.0, (rows, 1)), GRID.n, axis=1)  # a crusher: one t10 per row
    per_class = rng.uniform(0.0, 60.0, (rows, GRID.n))  # a t10 per parent class (size effect)
    for convention in APPEARANCE_CONVENTIONS:
        for t10 in (one_t10, per_class):
            batch = appearance_matrix(GRID, t10, batch_family, convention=convention)
            for k in range(rows):
                single_family = TFamily(TF.t10_pct, TF.tn_pct, scale=float(scale[k]))
                expected = appearance_matrix(GRID, t10[k], single_family, convention=convention)
                np.testing.assert_array_equal(batch[k], expected)
            np.testing.assert_allclose(batch.sum(axis=-2), 1.0, rtol=0.0, atol=1e-12)
    with pytest.raises(ValueError, match=r"t_family.scale of shape \(9,\) does not broadcast"):
        appearance_matrix(GRID, one_t10[0], batch_family)


# --- the t-family scale ----------------------------------------------------------------------------


def test_scale_one_is_the_table_bit_for_bit() -> None:
    t10 = np.linspace(0.0, 100.0, 401)
    today = TF.knots_pct(t10)
    for family in (
        TFamily(TF.t10_pct, TF.tn_pct, scale=1.0),
        TFamily(TF.t10_pct, TF.tn_pct, scale=1),
        ORE.with_values(t_family_scale=1.0).t_family,
    ):
        assert family.scale == 1.0
        np.testing.assert_array_equal(family.knots_pct(t10), today)
    ones = TFamily(TF.t10_pct, TF.tn_pct, scale=np.ones(7))
    np.testing.assert_array_equal(
        ones.knots_pct(np.broadcast_to(t10, (7, t10.size))), np.broadcast_to(today, (7, *today.shape))
    )
    feeds = np.broadcast_to(PRIMARY, (7, GRID.n))
    for convention in APPEARANCE_CONVENTIONS:
        t10_row = np.full(GRID.n, 8.0)
        reference = appearance_matrix(GRID, t10_row, TF, convention=convention)
        np.testing.assert_array_equal(
            appearance_matrix(GRID, np.broadcast_to(t10_row, (7, GRID.n)), ones, convention=convention),
            np.broadcast_to(reference, (7, GRID.n, GRID.n)),
        )
        for ore in (ORE, ORE_SK):
            reference = impact_breakage(GRID, PRIMARY, 500.0, ore, convention=convention)
            batch = impact_breakage(
                GRID, feeds, 500.0, ore.with_values(t_family_scale=np.ones(7)), convention=convention
            )
            np.testing.assert_array_equal(batch, np.broadcast_to(reference, feeds.shape))


def test_scale_is_read_from_config_and_defaults_to_one() -> None:
    table = {"t10": TF.t10_pct.tolist(), **{f"t{n}": TF.tn_pct[n].tolist() for n in TF.tn_pct}}
    ore = {"a_pct": 62.0, "b_t_per_kwh": 0.9, "t_family": table}
    assert OreBreakage.from_config(ore).t_family.scale == 1.0
    scaled = OreBreakage.from_config({**ore, "t_family": {**table, "scale": 1.5}})
    assert scaled.t_family.scale == 1.5
    t10 = np.array([5.0, 20.0])
    np.testing.assert_array_equal(
        scaled.t_family.knots_pct(t10), TFamily(TF.t10_pct, TF.tn_pct, 1.5).knots_pct(t10)
    )


def test_scale_widens_the_product_around_t10_and_keeps_t10() -> None:
    t10 = np.array([2.0, 10.0, 25.0, 45.0])
    base = TF.knots_pct(t10)  # columns: t1, t2, t4, t10, t25, t50, t75
    wide = TFamily(TF.t10_pct, TF.tn_pct, scale=2.0).knots_pct(t10)
    narrow = TFamily(TF.t10_pct, TF.tn_pct, scale=0.5).knots_pct(t10)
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
        family = TFamily(TF.t10_pct, TF.tn_pct, scale=s)
        np.testing.assert_array_equal(family.knots_pct(0.0), [100.0, 0, 0, 0, 0, 0, 0])
        for convention in APPEARANCE_CONVENTIONS:
            np.testing.assert_array_equal(
                appearance_matrix(GRID, np.zeros(GRID.n), family, convention=convention), np.eye(GRID.n)
            )


@pytest.mark.parametrize("convention", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("t10", [1.0, 8.0, 15.0])  # with s = 1.5 t2' stays below 100 %
def test_scaled_product_passes_y_over_10_with_t10_and_is_wider(convention: str, t10: float) -> None:
    # a grid with sieves at Y/2, Y/10 and Y/75 of the parent class reads the knots off the product
    parent = 3
    y = GRID.representative_m[parent]
    grid = psd.SizeGrid(np.sort(np.concatenate([GRID.upper_m, y / np.array([2.0, 10.0, 75.0])]))[::-1])
    assert grid.representative_m[parent] == y
    feed = np.eye(grid.n)[parent]
    passing = {}
    for s in (1.0, 1.5):
        family = TFamily(TF.t10_pct, TF.tn_pct, scale=s)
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
        grid, np.full(grid.n, t10), TFamily(TF.t10_pct, TF.tn_pct, scale=1.5), convention=convention
    )
    sieve = int(np.flatnonzero(grid.upper_m == y / 10.0)[0])
    assert cum[sieve, parent] == pytest.approx(t10 / 100.0, abs=1e-12)


# --- devices -------------------------------------------------------------------------------------


def apply_each(device_for_row: Any, feeds: np.ndarray) -> np.ndarray:
    return np.array([device_for_row(k).apply(GRID, feeds[k]) for k in range(feeds.shape[0])])


def test_screen_with_array_parameters_equals_loop() -> None:
    rng = np.random.default_rng(21)
    rows = 8
    p = {
        "d50c_m": rng.uniform(0.2, 1.5, rows),
        "alpha": rng.uniform(1.0, 20.0, rows),
        "bypass": rng.uniform(0.0, 0.2, rows),
    }
    feeds = random_feeds(rng, rows)
    np.testing.assert_array_equal(
        Screen(name="s", **p).apply(GRID, feeds), apply_each(lambda k: Screen(name="s", **row(p, k)), feeds)
    )
    under, over = Screen(name="s", **p).split(GRID, feeds)
    for k in range(rows):
        expected = Screen(name="s", **row(p, k)).split(GRID, feeds[k])
        np.testing.assert_array_equal(under[k], expected[0])
        np.testing.assert_array_equal(over[k], expected[1])


def test_screen_oversize_devices_run_per_row_and_rows_without_oversize_skip_them() -> None:
    rng = np.random.default_rng(22)
    rows = 6
    feeds = random_feeds(rng, rows)
    # rows 1 and 4: a sharp screen with all the feed below its cut: no oversize mass at all
    feeds[[1, 4]] = np.where(GRID.upper_m < 0.05, feeds[[1, 4]], 0.0)
    feeds[[1, 4]] /= feeds[[1, 4]].sum(axis=1, keepdims=True)
    p = {
        "d50c_m": rng.uniform(0.6, 1.2, rows),
        "alpha": np.where(np.isin(np.arange(rows), [1, 4]), 1e4, rng.uniform(2.0, 6.0, rows)),
        "bypass": np.where(np.isin(np.arange(rows), [1, 4]), 0.0, 0.03),
    }
    breaker = {
        "k1_m": rng.uniform(0.2, 0.4, rows),
        "k2_m": rng.uniform(0.5, 0.8, rows),
        "t10_pct": rng.uniform(2.0, 20.0, rows),
    }
    ore = {"a_pct": rng.uniform(50.0, 80.0, rows), "t_family_scale": rng.uniform(0.5, 2.0, rows)}

    def grizzly(values: dict, breaker_values: dict, ore_values: dict) -> Screen:
        rock_breaker = Crusher(name="rb", ore=ORE.with_values(**ore_values), **breaker_values)
        return Screen(name="g", **values, oversize=(rock_breaker,))

    batch_grizzly = grizzly(p, breaker, ore)
    assert np.all(batch_grizzly.split(GRID, feeds)[1][[1, 4]].sum(axis=1) == 0.0)
    batch = batch_grizzly.apply(GRID, feeds)
    loop = apply_each(lambda k: grizzly(row(p, k), row(breaker, k), row(ore, k)), feeds)
    np.testing.assert_array_equal(batch, loop)
    np.testing.assert_array_equal(batch[[1, 4]], feeds[[1, 4]])  # nothing to break: the feed back
    assert_rows_conserve_mass(batch, feeds)


def test_crusher_with_array_parameters_equals_loop() -> None:
    rng = np.random.default_rng(23)
    rows = 7
    p = {
        "k1_m": rng.uniform(0.05, 0.2, rows),
        "k2_m": rng.uniform(0.25, 0.6, rows),
        "k3": rng.uniform(1.0, 4.0, rows),
        "t10_pct": rng.uniform(2.0, 40.0, rows),
    }
    p["k3"][:3] = [2.0, 0.5, 1.0]  # exponents NumPy evaluates without pow for a scalar
    scale = rng.uniform(0.4, 2.5, rows)
    feeds = random_feeds(rng, rows)
    for appearance in APPEARANCE_CONVENTIONS:
        batch_ore = ORE.with_values(t_family_scale=scale)
        batch = Crusher(name="c", ore=batch_ore, appearance=appearance, **p).apply(GRID, feeds)

        def crusher(k: int, appearance: str = appearance) -> Crusher:
            return Crusher(
                name="c", ore=ORE.with_values(t_family_scale=scale[k]), appearance=appearance, **row(p, k)
            )

        loop = apply_each(crusher, feeds)
        np.testing.assert_array_equal(batch, loop)
        assert_rows_conserve_mass(batch, feeds)
        assert np.all(batch[GRID.representative_m[None, :] >= p["k2_m"][:, None]] < 1e-14)
    # scalar parameters on a batch of feeds: one B for all rows, each row as alone
    jaw = Crusher(name="c", ore=ORE, k1_m=0.1, k2_m=0.3, t10_pct=12.0)
    np.testing.assert_array_equal(jaw.apply(GRID, feeds), apply_each(lambda k: jaw, feeds))
    classification = Crusher(name="c", ore=ORE, **p).classification(GRID.representative_m)
    assert classification.shape == (rows, GRID.n)


@pytest.mark.parametrize("kind", [TransferPoint, OreBin, Stockpile])
def test_drops_with_array_heights_and_ore_equal_loop(kind: type) -> None:
    rng = np.random.default_rng(24)
    rows = 6
    height = rng.uniform(1.0, 40.0, rows)
    height[2] = 0.0  # a row without a drop: exactly the feed, as the scalar device
    ore = {
        "a_pct": rng.uniform(40.0, 80.0, rows),
        "b_t_per_kwh": rng.uniform(0.4, 2.0, rows),
        "t_family_scale": rng.uniform(0.5, 2.0, rows),
    }
    extra = {"count": 3} if kind is TransferPoint else {}
    feeds = random_feeds(rng, rows)
    batch = kind(name="d", ore=ORE.with_values(**ore), drop_height_m=height, **extra).apply(GRID, feeds)
    loop = apply_each(
        lambda k: kind(name="d", ore=ORE.with_values(**row(ore, k)), drop_height_m=height[k], **extra), feeds
    )
    np.testing.assert_array_equal(batch, loop)
    np.testing.assert_array_equal(batch[2], feeds[2])
    assert_rows_conserve_mass(batch, feeds)
    assert np.all(psd.passing(batch) >= psd.passing(feeds) - 1e-12)  # drops never coarsen


def test_devices_refuse_parameters_that_do_not_fit_the_feed() -> None:
    crusher = Crusher(name="c", ore=ORE, k1_m=np.full(3, 0.1), k2_m=0.3, t10_pct=10.0)
    message = r"crusher 'c': k1_m has shape \(3,\), which does not broadcast to the feed's leading shape \(\)"
    with pytest.raises(ValueError, match=message):
        crusher.apply(GRID, PRIMARY)
    screen = Screen(name="g", d50c_m=1.0, alpha=4.0, oversize=(crusher,))
    with pytest.raises(ValueError, match=r"crusher 'c': k1_m has shape \(3,\).*\(2,\)"):
        screen.apply(GRID, np.broadcast_to(PRIMARY, (2, GRID.n)))
    drop = TransferPoint(name="t", ore=ORE.with_values(b_t_per_kwh=np.ones(4)), drop_height_m=3.0)
    with pytest.raises(ValueError, match=r"transfer 't': ore b_t_per_kwh has shape \(4,\)"):
        drop.apply(GRID, np.broadcast_to(PRIMARY, (5, GRID.n)))


# --- flowsheet -----------------------------------------------------------------------------------


def circuit_with(values: dict[str, Any]) -> list[dict]:
    specs = copy.deepcopy(CIRCUIT)
    specs[0]["d50c_m"] = values["grizzly_d50c_m"]
    specs[0]["oversize"][0]["t10_pct"] = values["breaker_t10_pct"]
    specs[1]["drop_height_m"] = values["ore_pass_m"]
    specs[2]["k2_m"] = values["gyratory_k2_m"]
    specs[2]["t10_pct"] = values["gyratory_t10_pct"]
    specs[3]["drop_height_m"] = values["conveyor_m"]
    return specs


def test_flowsheet_batch_of_parameter_rows_equals_loop() -> None:
    rng = np.random.default_rng(7)
    rows = 7
    values = {
        "grizzly_d50c_m": rng.uniform(0.7, 1.3, rows),
        "breaker_t10_pct": rng.uniform(2.0, 10.0, rows),
        "ore_pass_m": rng.uniform(10.0, 40.0, rows),
        "gyratory_k2_m": rng.uniform(0.3, 0.45, rows),
        "gyratory_t10_pct": rng.uniform(4.0, 15.0, rows),
        "conveyor_m": rng.uniform(1.0, 5.0, rows),
    }
    ore = {
        "a_pct": rng.uniform(45.0, 80.0, rows),
        "b_t_per_kwh": rng.uniform(0.5, 1.5, rows),
        "t_family_scale": rng.uniform(0.5, 2.0, rows),
    }
    for base in (ORE, ORE_SK):
        devices = build_flowsheet(circuit_with(values), base.with_values(**ore))
        feeds = np.broadcast_to(PRIMARY, (rows, GRID.n))
        batch = run_flowsheet(GRID, feeds, devices)
        assert [name for name, _ in batch] == ["grizzly", "ore_pass", "gyratory", "conveyors", "stockpile"]
        loop = [
            run_flowsheet(
                GRID, PRIMARY, build_flowsheet(circuit_with(row(values, k)), base.with_values(**row(ore, k)))
            )
            for k in range(rows)
        ]
        previous = feeds
        for step, (name, products) in enumerate(batch):
            np.testing.assert_array_equal(products, np.array([run[step][1] for run in loop]), err_msg=name)
            assert_rows_conserve_mass(products, feeds)
            assert np.all(psd.passing(products) >= psd.passing(previous) - 1e-12)
            previous = products
        # the rows differ: the parameters matter
        assert np.ptp([psd.size_at_passing(GRID, p, 0.8) for p in batch[-1][1]]) > 0.0


def test_scalar_flowsheet_on_a_batch_of_feeds_equals_loop() -> None:
    rng = np.random.default_rng(8)
    feeds = random_feeds(rng, 5)
    devices = build_flowsheet(CIRCUIT, ORE)
    batch = run_flowsheet(GRID, feeds, devices)
    for k in range(feeds.shape[0]):
        for (name, products), (_, single) in zip(batch, run_flowsheet(GRID, feeds[k], devices), strict=True):
            np.testing.assert_array_equal(products[k], single, err_msg=name)
    with pytest.raises(ValueError, match="feed must be PSDs with 33 classes"):
        run_flowsheet(GRID, feeds[:, :-1] / feeds[:, :-1].sum(axis=1, keepdims=True), devices)


# --- bad arrays ----------------------------------------------------------------------------------


def test_bad_parameter_arrays_are_refused_naming_the_key() -> None:
    with pytest.raises(ValueError, match=r"A \(t10 limit, %\) must be in \(0, 100\], got nan at index 1"):
        ORE.with_values(a_pct=np.array([60.0, np.nan, 70.0]))
    with pytest.raises(ValueError, match=r"b must be finite and > 0, got -0\.5 at index 2"):
        ORE.with_values(b_t_per_kwh=np.array([0.9, 1.0, -0.5]))
    with pytest.raises(ValueError, match=r"b must be finite and > 0, got inf at index 0"):
        OreBreakage(62.0, np.array([np.inf, 1.0]), TF)
    with pytest.raises(ValueError, match=r"t_family\.scale must be finite and > 0, got 0\.0$"):
        TFamily(TF.t10_pct, TF.tn_pct, scale=0.0)
    with pytest.raises(ValueError, match=r"t_family\.scale must be finite and > 0, got -1\.0 at index 1"):
        ORE.with_values(t_family_scale=np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match=r"t_family\.scale must be finite and > 0, got nan"):
        TFamily(TF.t10_pct, TF.tn_pct, scale=np.array([[1.0], [np.nan]]))
    with pytest.raises(ValueError, match="ore parameter arrays do not broadcast together"):
        ORE.with_values(a_pct=np.full(3, 60.0), b_t_per_kwh=np.ones(4))
    spec = {
        "type": "crusher",
        "name": "jaw",
        "k1_m": np.array([0.1, 0.3, 0.2]),
        "k2_m": np.array([0.2, 0.25, 0.3]),
        "t10_pct": 10.0,
    }
    with pytest.raises(
        ValueError, match=r"crusher 'jaw': k1_m \(0\.3\) must be smaller than k2_m \(0\.25\) at index 1"
    ):
        build_flowsheet([spec], ORE)
    with pytest.raises(ValueError, match=r"crusher 'jaw': t10_pct must be in \(0, 100\], got nan at index 0"):
        build_flowsheet([{**spec, "k1_m": 0.1, "k2_m": 0.3, "t10_pct": np.array([np.nan, 5.0])}], ORE)
    with pytest.raises(
        ValueError, match=r"transfer 't': drop_height_m must be finite and ≥ 0, got -3\.0 at index 1"
    ):
        build_flowsheet([{"type": "transfer", "name": "t", "drop_height_m": np.array([1.0, -3.0])}], ORE)
    with pytest.raises(ValueError, match=r"screen 'g': bypass must be in \[0, 1\), got 1\.0 at index 0"):
        build_flowsheet(
            [{"type": "grizzly", "name": "g", "d50c_m": 1.0, "alpha": 4.0, "bypass": np.array([1.0])}], ORE
        )
    with pytest.raises(ValueError, match=r"transfer 't': count must be an integer ≥ 1"):
        build_flowsheet(
            [{"type": "transfer", "name": "t", "drop_height_m": 1.0, "count": np.array([1, 2])}], ORE
        )
    with pytest.raises(
        ValueError, match=r"alpha must be a finite number or an array of them, got dtype bool"
    ):
        Screen(name="s", d50c_m=1.0, alpha=np.array([True]))
    # a row whose t10 is too small to move anything out of a class that is all selected
    hopeless = Crusher(name="c", ore=ORE, k1_m=1e-7, k2_m=1e-6, t10_pct=np.array([10.0, 5e-324]))
    with pytest.raises(
        ValueError, match=r"crusher 'c': t10_pct 5e-324 breaks nothing out of class 0 .* at index 1"
    ):
        hopeless.apply(GRID, np.broadcast_to(PRIMARY, (2, GRID.n)))
