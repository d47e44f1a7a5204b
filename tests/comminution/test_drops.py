"""Drops broken by impact (cavefrag.comminution.drops): transfer points, ore bins and stockpiles, one
set of parameters and batches of parameter rows."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from tests.comminution.builders import (
    BATCH_GRID,
    BATCH_ORE,
    FEED,
    GRID,
    ORE,
    apply_each,
    assert_rows_conserve_mass,
    p50,
    random_feeds,
    row,
)


@pytest.mark.parametrize("device", [TransferPoint, OreBin, Stockpile])
def test_zero_drop_returns_feed(device: type) -> None:
    kwargs = {"count": 3} if device is TransferPoint else {}
    out = device(name="d", ore=ORE, drop_height_m=0.0, **kwargs).apply(GRID, FEED)
    np.testing.assert_array_equal(out, FEED)
    if device is not TransferPoint:
        np.testing.assert_array_equal(device(name="d", ore=ORE).apply(GRID, FEED), FEED)


def test_more_and_higher_drops_are_finer() -> None:
    def transfer(h: float, n: int) -> float:
        return p50(TransferPoint(name="t", ore=ORE, drop_height_m=h, count=n).apply(GRID, FEED))

    assert transfer(3.0, 4) < transfer(3.0, 2) < transfer(3.0, 1) < p50(FEED)
    assert transfer(20.0, 1) < transfer(3.0, 1)
    # count drops in series = the single drop applied count times
    once = TransferPoint(name="t", ore=ORE, drop_height_m=3.0)
    twice = TransferPoint(name="t", ore=ORE, drop_height_m=3.0, count=2)
    np.testing.assert_allclose(twice.apply(GRID, FEED), once.apply(GRID, once.apply(GRID, FEED)))
    # a bin with a filling drop breaks exactly like one transfer drop of the same height
    np.testing.assert_allclose(
        OreBin(name="b", ore=ORE, drop_height_m=10.0).apply(GRID, FEED),
        TransferPoint(name="t", ore=ORE, drop_height_m=10.0).apply(GRID, FEED),
        rtol=0,
        atol=1e-15,
    )


# --- batches -------------------------------------------------------------------------------------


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
    batch = kind(name="d", ore=BATCH_ORE.with_values(**ore), drop_height_m=height, **extra).apply(
        BATCH_GRID, feeds
    )
    loop = apply_each(
        lambda k: kind(name="d", ore=BATCH_ORE.with_values(**row(ore, k)), drop_height_m=height[k], **extra),
        feeds,
    )
    np.testing.assert_array_equal(batch, loop)
    np.testing.assert_array_equal(batch[2], feeds[2])
    assert_rows_conserve_mass(batch, feeds)
    assert np.all(psd.passing(batch) >= psd.passing(feeds) - 1e-12)  # drops never coarsen
