"""Circuit devices (cavefrag.comminution.devices): the screen and grizzly, the Whiten crusher, any device on
random PSDs, batches of parameter rows, and the stability cases of a crusher with K1 ≈ K2 and of feeds with
empty classes or no mass (docs/design.md §10)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import APPEARANCE_CONVENTIONS
from cavefrag.comminution.circuit import DEVICE_TYPES, build_device, run_flowsheet
from cavefrag.comminution.devices import Crusher, Grizzly, Screen
from cavefrag.comminution.drops import OreBin, Stockpile, TransferPoint
from cavefrag.comminution.psd import passing, rosin_rammler, size_at_passing
from tests.comminution.builders import (
    BATCH_GRID,
    BATCH_ORE,
    BATCH_PRIMARY,
    FEED,
    GRID,
    ONE_CLASS,
    ORE,
    REP,
    ROUND_OFF,
    SPECS,
    STABILITY_GRID,
    STABILITY_ORE,
    STABILITY_PRIMARY,
    apply_each,
    assert_finite_psd,
    assert_psd,
    assert_rows_conserve_mass,
    p50,
    random_feeds,
    row,
    strict,
)
from tests.stability_cases import CRUSHER_K1_CLOSE_TO_K2, CRUSHER_K1_NOT_BELOW_K2


def jaw(**kw: float | str) -> Crusher:
    params = {"k1_m": 0.15, "k2_m": 0.3, "k3": 2.3, "t10_pct": 15.0, **kw}
    return Crusher(name="jaw", ore=ORE, **params)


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


# --- batches: a batch of parameter rows equals the loop over its rows ----------------------------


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
        Screen(name="s", **p).apply(BATCH_GRID, feeds),
        apply_each(lambda k: Screen(name="s", **row(p, k)), feeds),
    )
    under, over = Screen(name="s", **p).split(BATCH_GRID, feeds)
    for k in range(rows):
        expected = Screen(name="s", **row(p, k)).split(BATCH_GRID, feeds[k])
        np.testing.assert_array_equal(under[k], expected[0])
        np.testing.assert_array_equal(over[k], expected[1])


def test_screen_oversize_devices_run_per_row_and_rows_without_oversize_skip_them() -> None:
    rng = np.random.default_rng(22)
    rows = 6
    feeds = random_feeds(rng, rows)
    # rows 1 and 4: a sharp screen with all the feed below its cut: no oversize mass at all
    feeds[[1, 4]] = np.where(BATCH_GRID.upper_m < 0.05, feeds[[1, 4]], 0.0)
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
        rock_breaker = Crusher(name="rb", ore=BATCH_ORE.with_values(**ore_values), **breaker_values)
        return Screen(name="g", **values, oversize=(rock_breaker,))

    batch_grizzly = grizzly(p, breaker, ore)
    assert np.all(batch_grizzly.split(BATCH_GRID, feeds)[1][[1, 4]].sum(axis=1) == 0.0)
    batch = batch_grizzly.apply(BATCH_GRID, feeds)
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
        batch_ore = BATCH_ORE.with_values(t_family_scale=scale)
        batch = Crusher(name="c", ore=batch_ore, appearance=appearance, **p).apply(BATCH_GRID, feeds)

        def crusher(k: int, appearance: str = appearance) -> Crusher:
            return Crusher(
                name="c",
                ore=BATCH_ORE.with_values(t_family_scale=scale[k]),
                appearance=appearance,
                **row(p, k),
            )

        loop = apply_each(crusher, feeds)
        np.testing.assert_array_equal(batch, loop)
        assert_rows_conserve_mass(batch, feeds)
        assert np.all(batch[BATCH_GRID.representative_m[None, :] >= p["k2_m"][:, None]] < 1e-14)
    # scalar parameters on a batch of feeds: one B for all rows, each row as alone
    jaw = Crusher(name="c", ore=BATCH_ORE, k1_m=0.1, k2_m=0.3, t10_pct=12.0)
    np.testing.assert_array_equal(jaw.apply(BATCH_GRID, feeds), apply_each(lambda k: jaw, feeds))
    classification = Crusher(name="c", ore=BATCH_ORE, **p).classification(BATCH_GRID.representative_m)
    assert classification.shape == (rows, BATCH_GRID.n)


def test_devices_refuse_parameters_that_do_not_fit_the_feed() -> None:
    crusher = Crusher(name="c", ore=BATCH_ORE, k1_m=np.full(3, 0.1), k2_m=0.3, t10_pct=10.0)
    message = r"crusher 'c': k1_m has shape \(3,\), which does not broadcast to the feed's leading shape \(\)"
    with pytest.raises(ValueError, match=message):
        crusher.apply(BATCH_GRID, BATCH_PRIMARY)
    screen = Screen(name="g", d50c_m=1.0, alpha=4.0, oversize=(crusher,))
    with pytest.raises(ValueError, match=r"crusher 'c': k1_m has shape \(3,\).*\(2,\)"):
        screen.apply(BATCH_GRID, np.broadcast_to(BATCH_PRIMARY, (2, BATCH_GRID.n)))
    drop = TransferPoint(name="t", ore=BATCH_ORE.with_values(b_t_per_kwh=np.ones(4)), drop_height_m=3.0)
    with pytest.raises(ValueError, match=r"transfer 't': ore b_t_per_kwh has shape \(4,\)"):
        drop.apply(BATCH_GRID, np.broadcast_to(BATCH_PRIMARY, (5, BATCH_GRID.n)))


def test_bad_parameter_arrays_of_devices_are_refused() -> None:
    with pytest.raises(
        ValueError, match=r"alpha must be a finite number or an array of them, got dtype bool"
    ):
        Screen(name="s", d50c_m=1.0, alpha=np.array([True]))
    # a row whose t10 is too small to move anything out of a class that is all selected
    hopeless = Crusher(name="c", ore=BATCH_ORE, k1_m=1e-7, k2_m=1e-6, t10_pct=np.array([10.0, 5e-324]))
    with pytest.raises(
        ValueError, match=r"crusher 'c': t10_pct 5e-324 breaks nothing out of class 0 .* at index 1"
    ):
        hopeless.apply(BATCH_GRID, np.broadcast_to(BATCH_PRIMARY, (2, BATCH_GRID.n)))


# --- stability: a crusher with K1 ≈ K2 -----------------------------------------------------------


def crusher(k1_m: float, k2_m: float, t10_pct: float = 20.0, appearance: str | None = None) -> Crusher:
    return Crusher(
        name="cone", ore=STABILITY_ORE, k1_m=k1_m, k2_m=k2_m, t10_pct=t10_pct, appearance=appearance
    )


@pytest.mark.parametrize(
    ("k1", "k2"),
    [(0.1, 0.1), (0.2, 0.1)],
    ids=CRUSHER_K1_NOT_BELOW_K2.ids(),
)
def test_a_crusher_with_k1_not_below_k2_is_refused(k1, k2):
    with pytest.raises(
        ValueError, match=rf"crusher 'cone': k1_m \({k1}\) must be smaller than k2_m \({k2}\)"
    ):
        crusher(k1, k2)


@pytest.mark.parametrize(
    ("k1", "k2"),
    [
        (0.1, 0.1 * (1 + 1e-12)),
        (0.1, float(np.nextafter(0.1, 1.0))),
        (1e-300, float(np.nextafter(1e-300, 1.0))),
    ],
    ids=CRUSHER_K1_CLOSE_TO_K2.ids(),
)
def test_a_crusher_with_k1_close_to_k2_is_the_sharp_classifier(k1, k2):
    sizes = STABILITY_GRID.representative_m
    with strict():
        near = crusher(k1, k2)
        c = near.classification(sizes)
        product = near.apply(STABILITY_GRID, STABILITY_PRIMARY)
    np.testing.assert_array_equal(c, np.where(sizes <= k1, 0.0, 1.0))  # the step at K1 = K2
    assert_finite_psd(product, STABILITY_PRIMARY)
    sharp = crusher(k1, k1 * (1.0 + 1e-6)).apply(
        STABILITY_GRID, STABILITY_PRIMARY
    )  # no class between K1 and K2 either
    np.testing.assert_allclose(product, sharp, rtol=0.0, atol=ROUND_OFF)


@pytest.mark.parametrize("appearance", APPEARANCE_CONVENTIONS)
@pytest.mark.parametrize("t10", [1e-12, 1e-6, 1e-3, 100.0])
def test_a_crusher_that_breaks_little_out_of_a_class_keeps_mass(appearance, t10):
    """Small t10: 1 − B_jj C_j → 0, material recirculates ~1/(1 − B_jj) times; the solution must not
    cancel those large numbers (it lost 1e-3 of the mass at t10 = 1e-12 %)."""
    with strict():
        product = crusher(0.1, 0.3, t10, appearance).apply(STABILITY_GRID, STABILITY_PRIMARY)
    assert_finite_psd(product, STABILITY_PRIMARY)
    assert np.all(product[STABILITY_GRID.representative_m >= 0.3] == 0.0)  # C = 1: all of it broken out


# --- stability: feeds with empty classes and zero-mass streams -----------------------------------


DEVICES = [
    Screen(name="screen", d50c_m=0.2, alpha=3.0, bypass=0.1),
    Grizzly(name="grizzly", d50c_m=0.5, alpha=3.0,
            oversize=(Crusher(name="breaker", ore=STABILITY_ORE, k1_m=0.3, k2_m=0.8, t10_pct=10.0),)),
    Crusher(name="crusher", ore=STABILITY_ORE, k1_m=0.1, k2_m=0.3, t10_pct=20.0),
    TransferPoint(name="transfer", ore=STABILITY_ORE, drop_height_m=5.0, count=2),
    OreBin(name="bin", ore=STABILITY_ORE, drop_height_m=10.0),
    Stockpile(name="stockpile", ore=STABILITY_ORE, drop_height_m=0.0),
]  # fmt: skip


def feeds() -> dict[str, np.ndarray]:
    gappy = STABILITY_PRIMARY.copy()
    gappy[1::2] = 0.0  # every other class empty
    out = {f"all-in-{name}": np.eye(STABILITY_GRID.n)[k] for name, k in ONE_CLASS.items()}
    return out | {"every-other-class-empty": gappy / gappy.sum()}


@pytest.mark.parametrize("feed_name", list(feeds()))
@pytest.mark.parametrize("device", DEVICES, ids=lambda d: d.name)
def test_every_device_takes_feeds_with_empty_classes(device, feed_name):
    feed = feeds()[feed_name]
    with strict():
        product = device.apply(STABILITY_GRID, feed)
    assert_finite_psd(product, feed)
    if feed_name == "all-in-pan":
        np.testing.assert_allclose(product, feed, rtol=0.0, atol=ROUND_OFF)  # nothing is finer than the pan


@pytest.mark.parametrize("device", DEVICES, ids=lambda d: d.name)
def test_a_zero_mass_stream_is_refused_by_every_device_and_the_circuit(device):
    with pytest.raises(ValueError, match=rf"{device.name}' feed mass fractions must sum to 1, got 0.0"):
        device.apply(STABILITY_GRID, np.zeros(STABILITY_GRID.n))
    with pytest.raises(ValueError, match=r"^feed mass fractions must sum to 1, got 0\.0$"):
        run_flowsheet(STABILITY_GRID, np.zeros(STABILITY_GRID.n), [device])


class Untouchable:
    """An oversize device that must not be given a (zero-mass) stream."""

    name = "untouchable"

    def apply(self, grid: psd.SizeGrid, retained: np.ndarray) -> np.ndarray:
        raise AssertionError(f"an oversize device was called with {retained.sum()!r} of mass")


def test_a_screen_with_no_oversize_mass_never_calls_its_oversize_devices():
    sharp = Grizzly(name="sharp", d50c_m=0.5, alpha=800.0, oversize=(Untouchable(),))
    fine = np.eye(STABILITY_GRID.n)[-1]
    assert sharp.split(STABILITY_GRID, fine)[1].sum() == 0.0  # e^{α(1−x)} overflows: exactly nothing oversize
    with strict():
        np.testing.assert_array_equal(sharp.apply(STABILITY_GRID, fine), fine)
