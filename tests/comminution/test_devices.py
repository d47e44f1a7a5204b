"""Handling-circuit devices and flowsheet runner (cavefrag.comminution.devices and .circuit)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import DEVICE_TYPES, build_device, build_flowsheet, run_flowsheet
from cavefrag.comminution.devices import Crusher, Grizzly, Screen
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from cavefrag.comminution.psd import passing, rosin_rammler, sieve_series, size_at_passing
from cavefrag.comminution.t_family import TFamily

TF = TFamily(
    np.array([10, 20, 30.0]),
    {
        2: [35, 59, 76],
        4: [21, 38, 53],
        25: [4.8, 9.8, 15],
        50: [2.7, 5.5, 8.5],
        75: [2.0, 4.0, 6.2],
    },
)
ORE = OreBreakage(60.0, 0.8, TF)
GRID = sieve_series(2.0, 1e-4)
REP = GRID.representative_m
FEED = rosin_rammler(GRID, 0.4, 1.1)

ROCK_BREAKER = {"type": "crusher", "name": "rock_breaker", "k1_m": 0.3, "k2_m": 0.6, "t10_pct": 10}
SPECS = [
    {
        "type": "grizzly",
        "name": "grizzly",
        "d50c_m": 0.8,
        "alpha": 4.0,
        "bypass": 0.05,
        "oversize": [ROCK_BREAKER],
    },
    {"type": "crusher", "name": "jaw", "k1_m": 0.15, "k2_m": 0.3, "k3": 2.3, "t10_pct": 15.0},
    {"type": "transfer", "name": "conveyors", "drop_height_m": 3.0, "count": 4},
    {"type": "bin", "name": "ore_bin", "drop_height_m": 10.0},
    {"type": "stockpile", "name": "stockpile", "drop_height_m": 20.0},
]


def jaw(**kw: float | str) -> Crusher:
    params = {"k1_m": 0.15, "k2_m": 0.3, "k3": 2.3, "t10_pct": 15.0, **kw}
    return Crusher(name="jaw", ore=ORE, **params)


def p50(psd: np.ndarray) -> float:
    return size_at_passing(GRID, psd, 0.5)


def assert_psd(psd: np.ndarray) -> None:
    assert psd.shape == (GRID.n,)
    assert np.all(psd >= 0.0)
    assert abs(psd.sum() - 1.0) <= 1e-12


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
    for _, psd in results:
        assert_psd(psd)
        assert np.all(passing(psd) >= passing(previous) - 1e-12)  # breakage only moves mass down
        assert p50(psd) < p50(previous)
        previous = psd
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


# --- screen --------------------------------------------------------------------------------------


def test_screen_split_sums_to_feed() -> None:
    screen = Screen(name="s", d50c_m=0.2, alpha=3.0, bypass=0.1)
    under, over = screen.split(GRID, FEED)
    assert np.all(under >= 0.0) and np.all(over >= 0.0)
    np.testing.assert_allclose(under + over, FEED, rtol=0, atol=1e-15)
    assert abs(under.sum() + over.sum() - FEED.sum()) <= 1e-12
    # more oversize for the coarse classes: E is monotone increasing in size
    ratio = over[FEED > 0] / FEED[FEED > 0]
    assert np.all(np.diff(ratio) <= 1e-15)  # classes are ordered coarse → fine
    # with nothing on the oversize the screen just splits and recombines
    np.testing.assert_allclose(screen.apply(GRID, FEED), FEED, rtol=0, atol=1e-15)


@pytest.mark.parametrize("bypass", [0.0, 0.05, 0.3])
@pytest.mark.parametrize("alpha", [0.5, 4.0, 40.0])
def test_screen_efficiency_limits(alpha: float, bypass: float) -> None:
    screen = Screen(name="s", d50c_m=0.5, alpha=alpha, bypass=bypass)
    fine, cut, coarse = screen.efficiency(np.array([1e-9, 0.5, 5e3]))
    assert fine == pytest.approx(bypass, abs=1e-8)
    assert cut == pytest.approx((1.0 + bypass) / 2.0, rel=1e-12)
    assert coarse == pytest.approx(1.0, abs=1e-12)
    # Whiten's form, directly
    x = np.array([0.3, 1.7])
    whiten = (np.exp(alpha * x) - 1) / (np.exp(alpha * x) + np.exp(alpha) - 2)
    expected = bypass + (1 - bypass) * whiten
    np.testing.assert_allclose(screen.efficiency(0.5 * x), expected, rtol=1e-12)


def test_screen_with_huge_cut_size_sends_only_bypass_to_oversize() -> None:
    under, over = Screen(name="s", d50c_m=1e6, alpha=4.0, bypass=0.07).split(GRID, FEED)
    assert over.sum() == pytest.approx(0.07, rel=1e-6)
    np.testing.assert_allclose(under, 0.93 * FEED, rtol=1e-6)
    under, over = Screen(name="s", d50c_m=1e-9, alpha=4.0, bypass=0.07).split(GRID, FEED)
    assert over.sum() == pytest.approx(1.0, abs=1e-12)


def test_screen_efficiency_is_overflow_safe_for_sharp_screens() -> None:
    screen = Screen(name="s", d50c_m=0.1, alpha=1e4, bypass=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        e = screen.efficiency(REP)
        out = screen.apply(GRID, FEED)
    assert np.all(np.isfinite(e))
    np.testing.assert_allclose(e[REP < 0.09], 0.2, atol=1e-15)
    np.testing.assert_allclose(e[REP > 0.11], 1.0, atol=1e-15)
    assert_psd(out)


def test_grizzly_with_rock_breaker_reduces_oversize() -> None:
    grizzly = build_device(SPECS[0], ORE)
    assert Grizzly is Screen and DEVICE_TYPES["grizzly"] is DEVICE_TYPES["screen"]
    assert [d.name for d in grizzly.oversize] == ["rock_breaker"]
    out = grizzly.apply(GRID, FEED)
    assert_psd(out)
    coarse = REP >= 0.8
    assert out[coarse].sum() < 0.5 * FEED[coarse].sum()
    # the breaker (K2 = 0.6 m) leaves nothing ≥ 0.6 m: what is left there is the grizzly undersize
    under, over = grizzly.split(GRID, FEED)
    np.testing.assert_allclose(out[REP >= 0.6], under[REP >= 0.6], rtol=0, atol=1e-15)
    assert over[coarse].sum() > 0.5 * FEED[coarse].sum()
    # the undersize is untouched: classes gain mass only from the breaker product
    assert np.all(out >= under - 1e-15)
    # without the breaker the grizzly changes nothing
    plain = build_device({**SPECS[0], "oversize": []}, ORE)
    np.testing.assert_allclose(plain.apply(GRID, FEED), FEED, rtol=0, atol=1e-15)


# --- crusher -------------------------------------------------------------------------------------


def test_crusher_classification_function() -> None:
    c = jaw(k3=2.0).classification(np.array([0.1, 0.15, 0.225, 0.3, 0.5]))
    np.testing.assert_allclose(c, [0.0, 0.0, 1.0 - 0.5**2, 1.0, 1.0], rtol=1e-14)


@pytest.mark.parametrize("appearance", ["t1_knot", "no_t1_knot"])
def test_crusher_passes_feed_below_k1_unchanged(appearance: str) -> None:
    fine = rosin_rammler(GRID, 0.01, 1.5)
    fine = np.where(REP <= 0.15, fine, 0.0)
    fine /= fine.sum()
    np.testing.assert_allclose(jaw(appearance=appearance).apply(GRID, fine), fine, rtol=0, atol=1e-14)


@pytest.mark.parametrize("appearance", ["t1_knot", "no_t1_knot"])
def test_crusher_product_is_finer_and_nothing_above_k2(appearance: str) -> None:
    out = jaw(appearance=appearance).apply(GRID, FEED)
    assert_psd(out)
    assert out[REP >= 0.3].sum() < 1e-14
    assert np.all(passing(out) >= passing(FEED) - 1e-12)
    assert p50(out) < p50(FEED)
    # classes below K1 only gain mass (breakage products arrive, nothing is taken out)
    assert np.all(out[REP <= 0.15] >= FEED[REP <= 0.15])


def test_crusher_finer_than_the_grid_keeps_the_pan() -> None:
    # K2 below the pan: every class, the pan included, is selected; the pan's breakage stays in
    # the pan, so it is discharged rather than recirculated forever
    out = jaw(k1_m=1e-7, k2_m=1e-6).apply(GRID, FEED)
    assert_psd(out)
    assert out[-1] == pytest.approx(1.0, abs=1e-12)


def test_harder_crushing_is_finer() -> None:
    soft, hard = jaw(t10_pct=5.0).apply(GRID, FEED), jaw(t10_pct=40.0).apply(GRID, FEED)
    tight = jaw(k1_m=0.05, k2_m=0.1).apply(GRID, FEED)
    assert p50(hard) < p50(soft)
    assert size_at_passing(GRID, tight, 0.8) < size_at_passing(GRID, soft, 0.8)


def test_t1_knot_crusher_is_coarser_at_low_t10() -> None:
    # with t1 = 100 % at Y less of a broken parent stays in the crushing zone to be selected again
    knot, continued = jaw(t10_pct=8.0), jaw(t10_pct=8.0, appearance="no_t1_knot")
    assert knot.appearance == "t1_knot"  # the default for crushers (Appearance())
    assert p50(knot.apply(GRID, FEED)) > 1.1 * p50(continued.apply(GRID, FEED))


# --- drops ---------------------------------------------------------------------------------------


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


# --- property test -------------------------------------------------------------------------------


psds = st.lists(st.one_of(st.just(0.0), st.floats(0.0, 1.0)), min_size=GRID.n, max_size=GRID.n).filter(
    lambda v: sum(v) > 1e-3
)
sizes = st.floats(1e-6, 3.0)
screens = st.builds(
    lambda d, a, b, broken: Screen(
        name="s",
        d50c_m=d,
        alpha=a,
        bypass=b,
        oversize=(Crusher(name="rb", ore=ORE, k1_m=d / 2, k2_m=d, t10_pct=20.0),) if broken else (),
    ),
    sizes,
    st.floats(1e-3, 1e4),
    st.floats(0.0, 0.999),
    st.booleans(),
)
crushers = st.builds(
    lambda k1, f, k3, t10: Crusher(name="c", ore=ORE, k1_m=k1, k2_m=k1 * f, k3=k3, t10_pct=t10),
    sizes,
    st.floats(1.01, 20.0),
    st.floats(0.1, 10.0),
    st.floats(0.1, 100.0),
)
drops = st.builds(
    lambda h, n: TransferPoint(name="t", ore=ORE, drop_height_m=h, count=n),
    st.floats(0.0, 100.0),
    st.integers(1, 5),
)
storage = st.builds(
    lambda cls, h: cls(name="b", ore=ORE, drop_height_m=h),
    st.sampled_from([OreBin, Stockpile]),
    st.floats(0.0, 100.0),
)


@settings(max_examples=150, deadline=None)
@given(raw=psds, device=st.one_of(screens, crushers, drops, storage))
def test_random_devices_keep_psds_valid(raw: list[float], device) -> None:
    feed = np.array(raw) / np.sum(raw)
    out = device.apply(GRID, feed)
    assert np.all(np.isfinite(out)) and np.all(out >= 0.0)
    assert abs(out.sum() - feed.sum()) <= 1e-12
    assert np.all(passing(out) >= passing(feed) - 1e-12)  # no device coarsens
    if isinstance(device, Screen):
        under, over = device.split(GRID, feed)
        assert np.all(under >= 0.0) and np.all(over >= 0.0)
        assert abs(under.sum() + over.sum() - feed.sum()) <= 1e-12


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
