"""Honest digits: batch-means errors, rounding to the error, batches of draw time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cavefrag.comminution.psd import SQRT2
from cavefrag.core.rounding import honest_round, significant
from cavefrag.hybrid.precision import (
    DRAW_SPEED_ERROR,
    SIZE_GRID_ERROR,
    batch_error,
    batch_windows,
    figure_error,
    p80_text,
    rounded,
    size_grid_error,
    three_digits,
)
from cavefrag.hybrid.windows import Window


@pytest.mark.parametrize(
    "value, error, expected",
    [
        (0.42372, 0.013, 0.424),  # leading 1: two digits of the error
        (0.42372, 0.03, 0.42),
        (142.6, 4.0, 143.0),
        (8.6137, 0.26, 8.6),
        (1147.0, 180.0, 1150.0),
        (0.42372, 0.0, 0.42372),  # no error: unchanged
        (0.42372, math.nan, 0.42372),
    ],
)
def test_a_figure_keeps_the_digits_its_error_has(value, error, expected):
    assert honest_round(value, error) == pytest.approx(expected, abs=1e-12)


def test_an_error_keeps_one_significant_digit_or_two_when_it_starts_with_one():
    assert significant(0.0347) == 0.03 and significant(0.0147) == 0.015 and significant(2.6) == 3.0


def test_batch_error_is_the_standard_error_of_the_mean_of_independent_batches():
    rng = np.random.default_rng(7)
    draws = rng.normal(1.0, 0.2, size=(20000, 4))
    errors = np.array([batch_error(row) for row in draws])
    # E[s²]/B = σ²/B: the mean of the squared errors is the variance of a 4-batch mean
    assert np.mean(errors**2) == pytest.approx(0.2**2 / 4, rel=0.03)
    assert np.std(draws.mean(axis=1)) == pytest.approx(0.1, rel=0.03)
    assert math.isnan(batch_error([1.0])) and math.isnan(batch_error([1.0, math.nan]))


def test_figure_error_adds_the_numerical_errors_in_quadrature():
    value, batches = 0.5, [0.48, 0.50, 0.52, 0.50]
    realisation = np.std(batches, ddof=1) / 2.0
    numerical = value * math.hypot(DRAW_SPEED_ERROR["p50_m"], SIZE_GRID_ERROR["p50_m"][SQRT2])
    result = figure_error("p50_m", value, batches, SQRT2)
    assert result["error"] == significant(math.hypot(realisation, numerical))
    assert result["numerical_error"] == significant(numerical)
    fines = figure_error("percent_below_1mm", 4.0, [4.0, 4.0, 4.0, 4.0], 2.0)  # pp, not relative
    assert fines["error"] == significant(math.hypot(DRAW_SPEED_ERROR["percent_below_1mm"], 0.33))


def test_the_size_grid_error_follows_the_measured_ratios():
    assert size_grid_error("p50_m", SQRT2) == SIZE_GRID_ERROR["p50_m"][SQRT2]
    assert size_grid_error("p50_m", 2.0) == SIZE_GRID_ERROR["p50_m"][2.0]
    assert size_grid_error("p50_m", 2**0.75) == pytest.approx(0.5 * (0.0093 + 0.067))  # halfway in ln r
    assert size_grid_error("p50_m", 1.1) == SIZE_GRID_ERROR["p50_m"][SQRT2]  # finer: the √2 value
    assert size_grid_error("p50_m", 3.0) == SIZE_GRID_ERROR["p50_m"][2.0]


def test_batches_split_each_window_into_equal_stretches_of_draw_time():
    batches = batch_windows([Window(0.0, 6.0), Window(6.0, 12.0)], 4)
    assert [(b.start_month, b.end_month) for b in batches[:4]] == [(0, 1.5), (1.5, 3), (3, 4.5), (4.5, 6)]
    assert batches[4].start_month == 6.0 and batches[-1].end_month == 12.0
    with pytest.raises(ValueError, match="batches must be ≥ 2"):
        batch_windows([Window(0.0, 6.0)], 1)


def test_without_an_error_three_significant_digits_are_kept():
    assert rounded({"primary": {"p50_m": 0.61234, "p80_m": 1.98765}}, None) == {
        "primary": {"p50_m": 0.612, "p80_m": 1.99}
    }


def test_a_figure_whose_error_vanishes_keeps_three_digits_and_percentages_two_decimals():
    assert figure_error("p50_m", 0.0523456, [0.0523456] * 4, SQRT2)["value"] == 0.0523  # the draw speed's
    assert figure_error("percent_oversize", 6.7e-14, [0.0] * 4, SQRT2)["value"] == 0.0


def test_a_legend_gives_p80_in_mm_with_the_digits_of_its_error():
    assert p80_text(0.14267, 0.0018) == "P80 142.7 ± 1.8 mm"
    assert p80_text(1.1451, 0.04) == "P80 1150 ± 40 mm"
    assert p80_text(0.61234, None) == "P80 612 mm"


def test_a_round_off_below_zero_is_printed_as_zero():
    assert str(honest_round(-1.0e-15, 0.4)) == "0.0"


def test_a_zero_figure_is_written_as_zero_never_minus_zero():
    for name in ("percent_oversize", "p80_m"):
        kept = three_digits(name, -0.0)
        assert kept == 0.0 and math.copysign(1.0, kept) == 1.0
    assert math.isnan(three_digits("p80_m", math.nan))
