"""Size classes, PSD conversions, percentiles and the primary distributions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cavefrag.comminution import psd
from tests.comminution.builders import ONE_CLASS, STABILITY_GRID, STABILITY_PRIMARY
from tests.stability_cases import NOT_A_PSD


def test_sqrt2_series_spacing_and_bounds():
    grid = psd.sieve_series(2.0, 1e-3)
    ratios = grid.upper_m[:-1] / grid.upper_m[1:]
    assert np.allclose(ratios, np.sqrt(2.0), rtol=1e-12)
    assert grid.upper_m[0] == 2.0
    assert grid.upper_m[-1] <= 1e-3 < grid.upper_m[-2]
    assert grid.lower_m[-1] == 0.0
    rep = grid.representative_m
    assert np.all((rep < grid.upper_m) & (rep > grid.lower_m))


def test_passing_and_retained_are_inverse(primary):
    cum = psd.passing(primary)
    assert cum[0] == pytest.approx(1.0, abs=1e-15)
    assert np.all(np.diff(cum) <= 0.0)
    assert np.allclose(psd.retained_from_passing(cum), primary, atol=1e-15)


def test_rosin_rammler_median_is_x50():
    grid = psd.sieve_series(4.0, 1e-4)  # 0.5 m is a sieve of this series
    retained = psd.rosin_rammler(grid, 0.5, 1.3)
    assert psd.size_at_passing(grid, retained, 0.5) == pytest.approx(0.5, rel=1e-12)
    # analytic passing at every sieve below the top
    analytic = 1.0 - np.exp(-np.log(2.0) * (grid.upper_m[1:] / 0.5) ** 1.3)
    assert np.allclose(psd.passing(retained)[1:], analytic, atol=1e-14)


def test_swebrec_median_and_top_size():
    grid = psd.sieve_series(4.0, 1e-4)
    retained = psd.swebrec(grid, x50_m=0.5, xmax_m=2.0, b=2.0)
    assert psd.size_at_passing(grid, retained, 0.5) == pytest.approx(0.5, rel=1e-12)
    assert retained[0] == 0.0  # nothing between 2 m (xmax) and 4 m
    assert psd.passing(retained)[1] == pytest.approx(1.0, abs=1e-15)


def test_fractal_grading_is_straight_in_log_log():
    grid = psd.sieve_series(1.0, 1e-4)
    retained = psd.fractal(grid, 1.0, 2.5)
    cum = psd.passing(retained)
    slopes = np.diff(np.log(cum)) / np.diff(np.log(grid.upper_m))
    assert np.allclose(slopes, 0.5, rtol=1e-10)


def test_p80_log_interpolation_between_sieves():
    grid = psd.SizeGrid(np.array([1.0, 0.1, 0.01]))
    retained = np.array([0.5, 0.4, 0.1])  # passing 1.0 at 1 m, 0.5 at 0.1 m, 0.1 at 0.01 m
    # 0.8 is 60 % of the way from 0.5 to 1.0 in passing → 10^(-1 + 0.6) m
    assert psd.size_at_passing(grid, retained, 0.8) == pytest.approx(10**-0.4, rel=1e-12)
    assert psd.passing_at(grid, retained, 10**-0.4) == pytest.approx(0.8, rel=1e-12)
    # inside the pan: linear to zero at size 0
    assert psd.size_at_passing(grid, retained, 0.05) == pytest.approx(0.005, rel=1e-12)


def test_from_table_reproduces_table_on_same_sieves():
    sizes = np.array([1.0, 0.5, 0.25, 0.125])
    table = np.array([0.1, 0.3, 0.4, 0.2])
    assert np.allclose(psd.from_table(psd.SizeGrid(sizes), sizes, table), table, atol=1e-15)


@pytest.mark.parametrize(
    ("retained", "message"),
    [
        ([0.5, 0.6], "must sum to 1"),
        ([1.2, -0.2], "negative mass fraction"),
        ([0.5, np.nan], "non-finite"),
    ],
)
def test_check_psd_rejects_bad_psds(retained, message):
    with pytest.raises(ValueError, match=message):
        psd.check_psd(retained)


def test_grid_rejects_ascending_sizes():
    with pytest.raises(ValueError, match="strictly descending"):
        psd.SizeGrid(np.array([0.1, 1.0]))


@given(st.lists(st.floats(0.0, 1.0), min_size=3, max_size=30).filter(lambda v: sum(v) > 1e-3))
def test_property_percentiles_monotone(values):
    retained = np.asarray(values) / np.sum(values)
    grid = psd.sieve_series(1.0, 1e-3 * 2 ** (-len(values) / 2))
    grid = psd.SizeGrid(grid.upper_m[: len(values)])
    retained = retained[: grid.n] / retained[: grid.n].sum()
    p50 = psd.size_at_passing(grid, retained, 0.5)
    p80 = psd.size_at_passing(grid, retained, 0.8)
    assert 0.0 < p50 <= p80 <= grid.upper_m[0]
    assert psd.passing_at(grid, retained, p80) == pytest.approx(0.8, abs=1e-9)


def test_summary_statistics_of_one_psd_are_its_row_of_the_batch(grid, primary):
    batch = np.stack([primary, np.roll(primary, 3), np.eye(grid.n)[4]])
    batch[1] /= batch[1].sum()
    rows = psd.psd_statistics(grid, batch, 1.5)
    assert rows.shape == (3, 4) and psd.psd_statistics(grid, batch).shape == (3, 3)
    for retained, row in zip(batch, rows, strict=True):
        stats = psd.summary_statistics(grid, retained, 1.5)
        assert list(stats) == list(psd.SUMMARY_STATISTICS) and list(stats.values()) == row.tolist()
        assert list(psd.summary_statistics(grid, retained)) == list(psd.SUMMARY_STATISTICS[:3])
        assert stats["p80_m"] == psd.size_at_passing(grid, retained, 0.8)
        below = 100.0 * psd.passing_at(grid, retained, 1e-3)
        assert stats["percent_below_1mm"] == pytest.approx(below, abs=1e-12)


def test_percent_oversize_is_never_below_zero_from_round_off():
    grid = psd.sieve_series(1.0, 1e-3)
    retained = np.zeros(grid.n)
    retained[3:7] = [0.1, 0.3, 0.2, 0.4]  # all finer than 0.8 m; the cumulative sum passes 1 + 2e-16 there
    assert 1.0 - float(psd.passing_at(grid, retained, 0.8)) < 0.0
    oversize = psd.summary_statistics(grid, retained, 0.8)["percent_oversize"]
    assert oversize == 0.0 and np.copysign(1.0, oversize) == 1.0  # 0.0, not -0.0 or -2e-14


# --- stability: PSDs with empty classes and streams that are not PSDs ----------------------------


@pytest.mark.parametrize("name", list(ONE_CLASS))
def test_p50_and_p80_of_all_mass_in_one_class_lie_inside_that_class(name):
    k = ONE_CLASS[name]
    stats = psd.summary_statistics(STABILITY_GRID, np.eye(STABILITY_GRID.n)[k])
    for key in ("p50_m", "p80_m"):
        assert STABILITY_GRID.lower_m[k] <= stats[key] <= STABILITY_GRID.upper_m[k]
    assert stats["p50_m"] < stats["p80_m"]


@pytest.mark.parametrize(
    ("retained", "message"),
    [
        (np.zeros(STABILITY_GRID.n), "must sum to 1, got 0.0"),
        (0.3 * STABILITY_PRIMARY, "must sum to 1, got 0.3"),
        (np.full(STABILITY_GRID.n, np.nan), "contains non-finite values"),
        (
            np.eye(STABILITY_GRID.n - 1)[0],
            f"the PSD has {STABILITY_GRID.n - 1} classes, the grid {STABILITY_GRID.n}",
        ),
    ],
    ids=NOT_A_PSD.ids(),
)
def test_p50_p80_and_passing_of_a_stream_that_is_not_a_psd_are_refused(retained, message):
    """These returned the top sieve (4 m) for a zero-mass stream and 2.4e8 m for 30 % of a PSD."""
    for helper in (
        lambda: psd.size_at_passing(STABILITY_GRID, retained, 0.8),
        lambda: psd.summary_statistics(STABILITY_GRID, retained),
        lambda: psd.passing_at(STABILITY_GRID, retained, 0.01),
    ):
        with pytest.raises(ValueError, match=message):
            helper()
