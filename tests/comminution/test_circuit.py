"""The flowsheet (cavefrag.comminution.circuit): devices built from their specs and run in order with
every intermediate kept, bad specs refused with a clear message, and batches of parameter rows."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.circuit import DEVICE_TYPES, build_device, build_flowsheet, run_flowsheet
from cavefrag.comminution.devices import Crusher, Screen
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from cavefrag.comminution.psd import passing
from tests.comminution.builders import (
    BATCH_GRID,
    BATCH_ORE,
    BATCH_ORE_SK,
    BATCH_PRIMARY,
    FEED,
    GRID,
    ORE,
    ROCK_BREAKER,
    SPECS,
    assert_psd,
    assert_rows_conserve_mass,
    p50,
    random_feeds,
    row,
)

# --- mass conservation ---------------------------------------------------------------------------


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s["name"])
def test_every_device_conserves_mass_and_changes_the_feed(spec: dict) -> None:
    out = build_device(spec, ORE).apply(GRID, FEED)
    assert_psd(out)
    assert abs(out.sum() - FEED.sum()) <= 1e-12
    assert p50(out) < p50(FEED)  # each of these devices breaks something


def test_flowsheet_keeps_every_intermediate_and_gets_finer() -> None:
    devices = build_flowsheet(SPECS, ORE)
    assert [type(d) for d in devices] == [Screen, Crusher, TransferPoint, OreBin, Stockpile]
    results = run_flowsheet(GRID, FEED, devices)
    assert [name for name, _ in results] == [s["name"] for s in SPECS]
    previous = FEED
    for _, product in results:
        assert_psd(product)
        assert np.all(passing(product) >= passing(previous) - 1e-12)  # breakage only moves mass down
        assert p50(product) < p50(previous)
        previous = product
    # the results are the devices applied one after the other
    np.testing.assert_allclose(results[1][1], devices[1].apply(GRID, results[0][1]), atol=1e-15)


def test_run_flowsheet_rejects_a_device_that_loses_mass() -> None:
    class Leaky:
        name = "leaky"

        def apply(self, grid, retained):
            return 0.999 * np.asarray(retained)

    with pytest.raises(ValueError, match=r"'leaky' does not conserve mass"):
        run_flowsheet(GRID, FEED, [Leaky()])


def test_run_flowsheet_checks_the_feed() -> None:
    with pytest.raises(ValueError, match="feed mass fractions must sum to 1"):
        run_flowsheet(GRID, 2 * FEED, ())
    with pytest.raises(ValueError, match="30 classes"):
        run_flowsheet(GRID, FEED[:-1] / FEED[:-1].sum(), ())
    assert run_flowsheet(GRID, FEED, ()) == []


# --- configuration errors ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        (
            {"type": "crusher", "name": "jaw", "k1_m": 0.3, "k2_m": 0.15, "t10_pct": 10},
            r"crusher 'jaw': k1_m \(0\.3\) must be smaller than k2_m \(0\.15\)",
        ),
        (
            {"type": "crusher", "name": "jaw", "k1_m": 0.3, "k2_m": 0.3, "t10_pct": 10},
            r"k1_m \(0\.3\) must be smaller than k2_m \(0\.3\)",
        ),
        (
            {"type": "mill", "name": "sag"},
            r"'sag': unknown device type 'mill'; allowed types: screen, grizzly, crusher, transfer",
        ),
        ({"name": "x"}, r"device 'x': missing key 'type'"),
        (
            {"type": "transfer", "name": "chute", "drop_height_m": -1.0},
            r"transfer 'chute': drop_height_m must be finite and ≥ 0, got -1\.0",
        ),
        (
            {"type": "stockpile", "name": "pile", "drop_height_m": -2},
            r"stockpile 'pile': drop_height_m must be finite and ≥ 0, got -2",
        ),
        (
            {"type": "screen", "name": "deck", "d50c_m": 0.1, "alpha": 3, "bypass": 1.0},
            r"screen 'deck': bypass must be in \[0, 1\), got 1\.0",
        ),
        (
            {"type": "grizzly", "name": "g", "d50c_m": 0.8, "alpha": 0.0},
            r"screen 'g': alpha must be finite and > 0, got 0\.0",
        ),
        (
            {"type": "grizzly", "name": "g", "d50c_m": 0.8, "alpha": -1},
            r"'g': alpha must be finite and > 0, got -1",
        ),
        (
            {"type": "crusher", "name": "jaw", "k1_m": 0.1, "k2_m": 0.2, "t10_pct": 100.5},
            r"crusher 'jaw': t10_pct must be in \(0, 100\], got 100\.5",
        ),
        (
            {"type": "crusher", "name": "jaw", "k1_m": 0.1, "k2_m": 0.2, "t10_pct": "15"},
            r"crusher 'jaw': t10_pct must be a finite number, got '15'",
        ),
        (
            {"type": "transfer", "name": "belt", "drop_height_m": 3.0, "count": 0},
            r"transfer 'belt': count must be ≥ 1, got 0",
        ),
        (
            {"type": "transfer", "name": "belt", "drop_height_m": 3.0, "count": 2.5},
            r"transfer 'belt': count must be an integer ≥ 1, got 2\.5",
        ),
        (
            {"type": "bin", "name": "ore_bin", "drop_height_m": 10.0, "capacity_t": 500},
            r"bin 'ore_bin': unexpected key 'capacity_t'",
        ),
        (
            {"type": "transfer", "name": "belt", "count": 2},
            r"transfer 'belt': missing key 'drop_height_m'",
        ),
        (
            {"type": "crusher", "name": "jaw", "k1_m": 0.1, "k2_m": 0.2, "t10_pct": 10, "appearance": "jk"},
            r"crusher 'jaw': appearance convention 'jk' is not one of t1_knot, no_t1_knot",
        ),
        (
            {"type": "crusher", "k1_m": 0.1, "k2_m": 0.2, "t10_pct": 10},
            r"unnamed crusher: missing key 'name'",
        ),
        (
            {"type": "grizzly", "name": "g", "d50c_m": 0.8, "alpha": 4, "oversize": "breaker"},
            r"grizzly 'g': oversize must be a list, got 'breaker'",
        ),
        (
            {"type": "grizzly", "name": "g", "d50c_m": 0.8, "alpha": 4, "oversize": [{"x": 1}]},
            r"device spec: missing key 'type'",
        ),
    ],
)
def test_bad_specs_are_rejected_with_a_clear_message(spec: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        build_device(spec, ORE)


def test_duplicate_names_are_rejected() -> None:
    with pytest.raises(ValueError, match=r"duplicate device name 'jaw'"):
        build_flowsheet([SPECS[1], {**SPECS[2], "name": "jaw"}], ORE)
    nested = {**SPECS[0], "oversize": [{**ROCK_BREAKER, "name": "jaw"}]}
    with pytest.raises(ValueError, match=r"duplicate device name 'jaw'"):
        build_flowsheet([nested, SPECS[1]], ORE)
    with pytest.raises(ValueError, match="must be a list of device specs"):
        build_flowsheet(SPECS[1], ORE)


def test_defaults() -> None:
    crusher = build_device({"type": "crusher", "name": "c", "k1_m": 0.1, "k2_m": 0.2, "t10_pct": 10}, ORE)
    assert crusher.k3 == 2.3
    assert crusher.appearance == ORE.appearance.crushers == "t1_knot"
    drop = build_device({"type": "transfer", "name": "t", "drop_height_m": 1}, ORE)
    assert drop.appearance == ORE.appearance.low_energy == "no_t1_knot"
    screen = build_device({"type": "screen", "name": "s", "d50c_m": 0.1, "alpha": 2}, ORE)
    assert (screen.bypass, screen.oversize, screen.alpha) == (0.0, (), 2.0)
    assert build_device({"type": "transfer", "name": "t", "drop_height_m": 1}, ORE).count == 1
    assert build_device({"type": "bin", "name": "b"}, ORE).drop_height_m == 0.0
    assert build_device({"type": "stockpile", "name": "p"}, ORE).drop_height_m == 0.0
    assert set(DEVICE_TYPES) == {"screen", "grizzly", "crusher", "transfer", "bin", "stockpile"}


# --- batches -------------------------------------------------------------------------------------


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
    for base in (BATCH_ORE, BATCH_ORE_SK):
        devices = build_flowsheet(circuit_with(values), base.with_values(**ore))
        feeds = np.broadcast_to(BATCH_PRIMARY, (rows, BATCH_GRID.n))
        batch = run_flowsheet(BATCH_GRID, feeds, devices)
        assert [name for name, _ in batch] == ["grizzly", "ore_pass", "gyratory", "conveyors", "stockpile"]
        loop = [
            run_flowsheet(
                BATCH_GRID,
                BATCH_PRIMARY,
                build_flowsheet(circuit_with(row(values, k)), base.with_values(**row(ore, k))),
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
        assert np.ptp([psd.size_at_passing(BATCH_GRID, p, 0.8) for p in batch[-1][1]]) > 0.0


def test_scalar_flowsheet_on_a_batch_of_feeds_equals_loop() -> None:
    rng = np.random.default_rng(8)
    feeds = random_feeds(rng, 5)
    devices = build_flowsheet(CIRCUIT, BATCH_ORE)
    batch = run_flowsheet(BATCH_GRID, feeds, devices)
    for k in range(feeds.shape[0]):
        for (name, products), (_, single) in zip(
            batch, run_flowsheet(BATCH_GRID, feeds[k], devices), strict=True
        ):
            np.testing.assert_array_equal(products[k], single, err_msg=name)
    with pytest.raises(ValueError, match="feed must be PSDs with 33 classes"):
        run_flowsheet(BATCH_GRID, feeds[:, :-1] / feeds[:, :-1].sum(axis=1, keepdims=True), devices)


def test_bad_parameter_arrays_in_specs_are_refused_naming_the_key() -> None:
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
        build_flowsheet([spec], BATCH_ORE)
    with pytest.raises(ValueError, match=r"crusher 'jaw': t10_pct must be in \(0, 100\], got nan at index 0"):
        build_flowsheet([{**spec, "k1_m": 0.1, "k2_m": 0.3, "t10_pct": np.array([np.nan, 5.0])}], BATCH_ORE)
    with pytest.raises(
        ValueError, match=r"transfer 't': drop_height_m must be finite and ≥ 0, got -3\.0 at index 1"
    ):
        build_flowsheet(
            [{"type": "transfer", "name": "t", "drop_height_m": np.array([1.0, -3.0])}], BATCH_ORE
        )
    with pytest.raises(ValueError, match=r"screen 'g': bypass must be in \[0, 1\), got 1\.0 at index 0"):
        build_flowsheet(
            [{"type": "grizzly", "name": "g", "d50c_m": 1.0, "alpha": 4.0, "bypass": np.array([1.0])}],
            BATCH_ORE,
        )
    with pytest.raises(ValueError, match=r"transfer 't': count must be an integer ≥ 1"):
        build_flowsheet(
            [{"type": "transfer", "name": "t", "drop_height_m": 1.0, "count": np.array([1, 2])}], BATCH_ORE
        )
