"""PSD charts of the cave (cavefrag.charts.psd): PNGs for realistic inputs, bad inputs refused."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest
from matplotlib.colors import to_rgba

from cavefrag.charts.psd import Bands, cave_to_mill_dem_chart, drawpoint_vs_time_chart
from cavefrag.comminution import psd
from cavefrag.hybrid.backanalysis import synthetic_measured
from tests.charts.helpers import PSD_PIXELS, assert_png

# -- realistic PSDs ------------------------------------------------------------------------------


@pytest.fixture
def psds(grid):
    """Primary, two drawpoint windows, their ξ = 1 contrast, devices and a SAG feed; sizes m."""

    def rr(x50_m, n):
        return psd.rosin_rammler(grid, x50_m, n)

    retained = {
        "primary": rr(0.6, 1.1),
        "drawpoint 0–6 mo": rr(0.45, 1.0),
        "drawpoint 6–12 mo": rr(0.35, 0.95),
        "ξ = 100 %, 0–6 mo": rr(0.12, 0.9),
        "ξ = 100 %, 6–12 mo": rr(0.07, 0.9),
        "jaw crusher": rr(0.12, 1.0),
        "stockpile": rr(0.10, 0.95),
        "SAG feed": rr(0.09, 0.9),
    }
    return grid, {name: psd.passing(r) for name, r in retained.items()}, retained


def measured_points(grid, retained, seed):
    sieves = np.geomspace(1.5, 0.01, 9)
    truth = psd.passing_at(grid, retained, sieves)
    m = synthetic_measured(truth, sieves, 0.02, seed, note="test")
    return m.sizes_m, m.passing


@pytest.mark.slow
def test_drawpoint_vs_time_chart(tmp_path, psds, keep_figure):
    grid, passing, retained = psds
    windows = [(k, passing[k]) for k in ("drawpoint 0–6 mo", "drawpoint 6–12 mo")]
    measured = [
        ("measured 0–6 mo", *measured_points(grid, retained["drawpoint 0–6 mo"], 1)),
        ("measured 6–12 mo", *measured_points(grid, retained["drawpoint 6–12 mo"], 2)),
    ]
    contrast = [(k, passing[k]) for k in ("ξ = 100 %, 0–6 mo", "ξ = 100 %, 6–12 mo")]
    path = tmp_path / "new" / "fig6.png"
    out = drawpoint_vs_time_chart(
        grid.upper_m,
        passing["primary"],
        windows,
        path,
        measured=measured,
        contrast=contrast,
        title="Drawpoint PSDs, ξ = 5 %",
    )
    assert out == path
    assert_png(path, PSD_PIXELS)
    (ax,) = [a for a in keep_figure[0].axes]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert to_rgba(lines["primary"].get_color()) == to_rgba("black")
    for window, meas, xi1 in zip(windows, measured, contrast, strict=True):
        colour = to_rgba(lines[window[0]].get_color())
        assert to_rgba(lines[meas[0]].get_color()) == colour and lines[meas[0]].get_linestyle() == "None"
        assert to_rgba(lines[xi1[0]].get_color()) == colour and lines[xi1[0]].get_linestyle() == "--"
    np.testing.assert_allclose(lines["primary"].get_xdata(), grid.upper_m * 1000.0)
    np.testing.assert_allclose(lines["primary"].get_ydata(), 100.0 * passing["primary"])
    assert ax.get_xscale() == "log" and ax.get_ylim() == (0.0, 100.0)
    assert "mm" in ax.get_xlabel() and "%" in ax.get_ylabel()


@pytest.mark.slow
def test_drawpoint_chart_without_extras_and_unpaired_measured(tmp_path, psds):
    grid, passing, retained = psds
    windows = [(k, passing[k]) for k in ("drawpoint 0–6 mo", "drawpoint 6–12 mo")]
    one = [("measured, all draw", *measured_points(grid, retained["drawpoint 0–6 mo"], 3))]
    drawpoint_vs_time_chart(grid.upper_m, passing["primary"], windows, tmp_path / "a.png")
    drawpoint_vs_time_chart(grid.upper_m, passing["primary"], windows, tmp_path / "b.png", measured=one)
    assert_png(tmp_path / "a.png", PSD_PIXELS)
    assert_png(tmp_path / "b.png", PSD_PIXELS)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ("short_primary", "primary_passing has"),
        ("nan_window", r"windows\[1\] \(drawpoint 6–12 mo\) contains non-finite"),
        ("no_windows", "windows is empty"),
        ("percent_window", r"windows\[0\].*fractions in \[0, 1\]"),
        ("increasing_sizes", "sizes_m must be strictly decreasing"),
        ("nan_sizes", "sizes_m contains non-finite"),
        ("measured_mismatch", r"measured\[0\] \(m\) passing has 8 values, expected 9"),
        ("measured_nan_size", r"measured\[0\] \(m\) sizes_m contains non-finite"),
        ("short_contrast", r"contrast\[0\] \(xi1\) has"),
        ("empty_label", r"windows\[0\] label must be a non-empty string"),
    ],
)
def test_drawpoint_chart_refuses_bad_input(tmp_path, psds, change, match):
    grid, passing, retained = psds
    sizes, primary = grid.upper_m.copy(), passing["primary"]
    windows = [(k, passing[k].copy()) for k in ("drawpoint 0–6 mo", "drawpoint 6–12 mo")]
    m_sizes, m_passing = measured_points(grid, retained["drawpoint 0–6 mo"], 1)
    measured, contrast = [("m", m_sizes, m_passing)], [("xi1", passing["ξ = 100 %, 0–6 mo"])]
    if change == "short_primary":
        primary = primary[:-1]
    elif change == "nan_window":
        windows[1][1][4] = np.nan
    elif change == "no_windows":
        windows = []
    elif change == "percent_window":
        windows[0] = (windows[0][0], 100.0 * windows[0][1])
    elif change == "increasing_sizes":
        sizes = sizes[::-1]
    elif change == "nan_sizes":
        sizes[3] = np.nan
    elif change == "measured_mismatch":
        measured = [("m", m_sizes, m_passing[:-1])]
    elif change == "measured_nan_size":
        measured = [("m", np.where(np.arange(m_sizes.size) == 2, np.nan, m_sizes), m_passing)]
    elif change == "short_contrast":
        contrast = [("xi1", passing["ξ = 100 %, 0–6 mo"][1:])]
    elif change == "empty_label":
        windows[0] = ("", windows[0][1])
    path = tmp_path / "bad.png"
    with pytest.raises(ValueError, match=match):
        drawpoint_vs_time_chart(sizes, primary, windows, path, measured=measured, contrast=contrast)
    assert not path.exists()


# -- cave to mill ------------------------------------------------------------------------------------


@pytest.mark.slow
def test_cave_to_mill_dem_chart(tmp_path, psds, keep_figure):
    grid, passing, retained = psds
    order = ("primary", "drawpoint 0–6 mo", "drawpoint 6–12 mo", "jaw crusher", "stockpile", "SAG feed")
    stages = [(k, passing[k]) for k in order]
    measured = measured_points(grid, retained["SAG feed"], 4)
    path = tmp_path / "figs" / "fig7.png"
    cave_to_mill_dem_chart(grid.upper_m, stages, path, measured_sag_feed=measured, title="DEM sector")
    assert_png(path, PSD_PIXELS)
    ax = keep_figure[0].axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert list(lines) == [*order, "measured SAG feed"]
    sag = lines["measured SAG feed"]
    assert sag.get_linestyle() == ":" and to_rgba(sag.get_color()) == to_rgba("black")
    assert sag.get_marker() not in (None, "None", "")
    assert len({to_rgba(lines[k].get_color()) for k in order}) == len(order)  # a colour map, not one colour
    assert ax.get_xscale() == "log" and "mm" in ax.get_xlabel() and "%" in ax.get_ylabel()


@pytest.mark.slow
def test_cave_to_mill_dem_chart_without_measured(tmp_path, psds):
    grid, passing, _ = psds
    cave_to_mill_dem_chart(grid.upper_m, [("primary", passing["primary"])], tmp_path / "c.png")
    assert_png(tmp_path / "c.png", PSD_PIXELS)


@pytest.mark.parametrize(
    ("stages_kind", "measured_kind", "match"),
    [
        ("empty", None, "stages is empty"),
        ("short", None, r"stages\[1\] \(SAG feed\) has"),
        ("nan", None, r"stages\[0\] \(primary\) contains non-finite"),
        ("ok", "mismatch", "measured_sag_feed passing has"),
        ("ok", "nan", "measured_sag_feed passing contains non-finite"),
        ("ok", "triple", "measured_sag_feed must be a"),
    ],
)
def test_cave_to_mill_dem_chart_refuses_bad_input(tmp_path, psds, stages_kind, measured_kind, match):
    grid, passing, retained = psds
    stages = [("primary", passing["primary"].copy()), ("SAG feed", passing["SAG feed"])]
    if stages_kind == "empty":
        stages = []
    elif stages_kind == "short":
        stages[1] = ("SAG feed", passing["SAG feed"][:-2])
    elif stages_kind == "nan":
        stages[0][1][0] = np.nan
    m_sizes, m_passing = measured_points(grid, retained["SAG feed"], 4)
    measured = {
        None: None,
        "mismatch": (m_sizes, m_passing[:-1]),
        "nan": (m_sizes, np.full(m_sizes.size, np.nan)),
        "triple": (m_sizes, m_passing, m_passing),
    }[measured_kind]
    with pytest.raises(ValueError, match=match):
        cave_to_mill_dem_chart(grid.upper_m, stages, tmp_path / "bad.png", measured_sag_feed=measured)


# -- uncertainty bands and Sobol indices ---------------------------------------------------------------


def test_bands_are_shaded_under_their_curves_in_their_colours(tmp_path, psds, keep_figure):
    grid, passing, _ = psds
    windows = [(k, passing[k]) for k in ("drawpoint 0–6 mo", "drawpoint 6–12 mo")]
    pairs = [(np.clip(p - 0.05, 0, 1), np.clip(p + 0.05, 0, 1)) for _, p in windows]
    primary = (np.clip(passing["primary"] - 0.02, 0, 1), passing["primary"])
    bands = Bands(pairs, "P5–P95 band (64 samples)")
    drawpoint_vs_time_chart(
        grid.upper_m, passing["primary"], windows, tmp_path / "a.png", bands=bands, primary_band=primary
    )
    ax = keep_figure[0].axes[0]
    shaded = ax.collections
    assert len(shaded) == 3  # two windows and the primary
    lines = {line.get_label(): line for line in ax.get_lines()}
    for (label, _), patch in zip(windows, shaded, strict=False):
        assert to_rgba(patch.get_facecolor()[0])[:3] == to_rgba(lines[label].get_color())[:3]
        assert patch.get_zorder() <= lines[label].get_zorder()  # the deterministic curve stays on top
    labels = ax.get_legend_handles_labels()[1]
    assert labels.count("P5–P95 band (64 samples)") == 1
    stages = [(k, passing[k]) for k in ("primary", "drawpoint 0–6 mo", "SAG feed")]
    cave_to_mill_dem_chart(
        grid.upper_m, stages, tmp_path / "b.png", bands=Bands([None, pairs[0], pairs[1]], "band")
    )
    assert len(keep_figure[1].axes[0].collections) == 2


@pytest.mark.parametrize(
    ("pairs", "match"),
    [
        ("one", "bands has 1 pairs for 2 curves"),
        ("reversed", "low passing exceeds the high"),
        ("nan", "bands\\[0\\] low"),
    ],
)
def test_bad_bands_are_refused(tmp_path, psds, pairs, match):
    grid, passing, _ = psds
    windows = [(k, passing[k]) for k in ("drawpoint 0–6 mo", "drawpoint 6–12 mo")]
    p = passing["drawpoint 0–6 mo"]
    given = {
        "one": [(p, p)],
        "reversed": [(np.clip(p + 0.1, 0, 1), np.clip(p - 0.1, 0, 1)), (p, p)],
        "nan": [(np.full_like(p, np.nan), p), (p, p)],
    }[pairs]
    with pytest.raises(ValueError, match=match):
        drawpoint_vs_time_chart(
            grid.upper_m, passing["primary"], windows, tmp_path / "x.png", bands=Bands(given, "b")
        )


def test_a_long_title_is_wrapped_to_fit_the_chart(tmp_path, psds, keep_figure):
    grid, passing, _ = psds
    windows = [(k, passing[k]) for k in ("drawpoint 0–6 mo", "drawpoint 6–12 mo")]
    title = "Illustrative mid-depth porphyry block cave (default example): drawpoint PSD vs draw time"
    drawpoint_vs_time_chart(grid.upper_m, passing["primary"], windows, tmp_path / "t.png", title=title)
    shown = keep_figure[-1].axes[0].get_title()
    assert shown.replace("\n", " ") == title and max(len(line) for line in shown.split("\n")) <= 80
