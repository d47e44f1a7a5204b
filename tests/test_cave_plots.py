"""Cave-sector charts (cavefrag.charts.psd, .sensitivity): PNGs for realistic inputs, bad inputs refused."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import LogNorm, to_rgba

from cavefrag.charts import psd as psd_charts
from cavefrag.charts import sections, sensitivity
from cavefrag.charts.psd import Bands, cave_to_mill_dem_chart, drawpoint_vs_time_chart
from cavefrag.charts.sections import ZONE_COLOURS, section_figsize, sector_section_chart
from cavefrag.charts.sensitivity import sensitivity_chart
from cavefrag.comminution import psd
from cavefrag.hybrid.backanalysis import synthetic_measured

PSD_PIXELS = (825, 1200)  # (8.0 x 5.5 in) at 150 dpi


def section_pixels(x, z, radius, outline):
    width, height = section_figsize(x, z, radius, outline)
    return (int(150 * height), int(150 * width))  # matplotlib truncates


def assert_png(path, pixels):
    """The PNG exists, has the figure's pixel size and is not a single colour."""
    assert path.is_file()
    image = mpimg.imread(path)
    assert image.shape[:2] == pixels
    colours = np.unique(image.reshape(-1, image.shape[-1]), axis=0)
    assert len(colours) > 20
    assert float(image[..., :3].std()) > 0.01
    assert plt.get_fignums() == []  # the figure was closed


@pytest.fixture(autouse=True)
def no_open_figures():
    """Each test starts without figures (another test file on the same worker may have left one)."""
    plt.close("all")


@pytest.fixture
def keep_figure(monkeypatch):
    """Record the figure each chart saves (it is still written and closed)."""
    saved = []
    original = psd_charts._save

    def spy(fig, path):
        saved.append(fig)
        return original(fig, path)

    monkeypatch.setattr(psd_charts, "_save", spy)
    monkeypatch.setattr(sensitivity, "_save", spy)
    monkeypatch.setattr(sections, "save_png", spy)
    return saved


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


# -- ξ back-analysis ---------------------------------------------------------------------------------


@pytest.fixture
def slab():
    """Elements in a 2 m slab above a drawbell: x, z (m), radius (m), a strain-like quantity with zeros."""
    rng = np.random.default_rng(11)
    n = 600
    x = rng.uniform(-15.0, 15.0, n)
    z = rng.uniform(0.0, 40.0, n) + 0.3 * np.abs(x)
    radius = rng.uniform(0.25, 0.7, n)
    strain = rng.exponential(0.2, n) * np.exp(-np.abs(x) / 4.0)
    strain[rng.choice(n, 50, replace=False)] = 0.0  # never sheared
    outline = np.array([[-15.0, 4.5], [-3.0, 0.9], [-2.0, 0.0], [2.0, 0.0], [3.0, 0.9], [15.0, 4.5]])
    return x, z, radius, strain, outline


@pytest.mark.parametrize("log", [False, True], ids=["linear", "log"])
def test_sector_section_chart(tmp_path, keep_figure, slab, log):
    x, z, radius, strain, outline = slab
    path = tmp_path / "sections" / f"strain_{log}.png"
    sector_section_chart(
        x, z, radius, strain, path, label="shear strain Γ", unit="-", log=log, outline=outline, title="y = 0"
    )
    assert_png(path, section_pixels(x, z, radius, outline))
    assert section_pixels(x, z, radius, outline)[1] < 1200  # a tall section gets a narrower figure
    fig = keep_figure[0]
    ax, cax = fig.axes
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "z (m)" and ax.get_aspect() == 1.0
    assert cax.get_ylabel() == "shear strain Γ (-)"
    (circles,) = ax.collections
    assert isinstance(circles.norm, LogNorm) is log
    if log:
        smallest = strain[strain > 0].min()
        assert circles.norm.vmin == smallest and circles.get_array().min() == smallest
    (floor,) = ax.get_lines()
    assert to_rgba(floor.get_color()) == to_rgba("grey")


def test_sector_section_chart_without_outline(tmp_path, slab):
    x, z, radius, _, _ = slab
    sector_section_chart(x, z, radius, z, tmp_path / "z.png", label="height", unit="m")
    assert_png(tmp_path / "z.png", section_pixels(x, z, radius, None))


def test_a_zone_section_colours_each_element_by_its_zone_name(tmp_path, keep_figure, slab):
    x, z, radius, _, outline = slab
    codes = (np.arange(x.size) % 3).astype(float)
    names = ("plug", "shearing", "stagnant")
    path = tmp_path / "zones.png"
    sector_section_chart(
        x, z, radius, codes, path, label="flow zone", unit="", outline=outline, categories=names
    )
    assert_png(path, section_pixels(x, z, radius, outline))
    ax, cax = keep_figure[0].axes
    (circles,) = ax.collections
    colours = circles.get_facecolors()
    for k, name in enumerate(names):
        assert np.allclose(colours[codes == k][:, :3], to_rgba(ZONE_COLOURS[name])[:3])
    assert [t.get_text() for t in cax.get_yticklabels()] == list(names) and cax.get_ylabel() == "flow zone"
    with pytest.raises(ValueError, match="codes 0–2"):
        sector_section_chart(x, z, radius, codes + 0.5, path, label="zone", unit="", categories=names)


@pytest.mark.parametrize(
    ("change", "kwargs", "match"),
    [
        ({"z": np.zeros(5)}, {}, "z_m has 5 values, expected 600"),
        ({"values": np.ones(599)}, {}, "values has 599 values"),
        ({"x": np.full(600, np.nan)}, {}, "x_m contains non-finite"),
        ({"values": np.full(600, np.nan)}, {}, "values contains non-finite"),
        ({"radius": np.zeros(600)}, {}, "radius_m must be > 0"),
        ({"x": [], "z": [], "radius": [], "values": []}, {}, "x_m is empty"),
        ({"values": np.zeros(600)}, {"log": True}, "values has no positive value"),
        ({}, {"outline": np.zeros((4, 3))}, r"outline must be an \(n, 2\) array"),
        ({}, {"outline": [[0.0, np.nan], [1.0, 1.0]]}, "outline contains non-finite"),
        ({}, {"label": ""}, "label must be a non-empty string"),
    ],
)
def test_sector_section_chart_refuses_bad_input(tmp_path, slab, change, kwargs, match):
    x, z, radius, strain, _ = slab
    arrays = {"x": x, "z": z, "radius": radius, "values": strain, **change}
    options = {"label": "strain", "unit": "-", **kwargs}
    with pytest.raises(ValueError, match=match):
        sector_section_chart(
            arrays["x"], arrays["z"], arrays["radius"], arrays["values"], tmp_path / "bad.png", **options
        )
    assert not (tmp_path / "bad.png").exists()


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


def test_sensitivity_chart(tmp_path, keep_figure):
    import pandas as pd

    rows = [
        {
            "window": "06-12mo",
            "stage": stage,
            "statistic": stat,
            "input": f"k{i}",
            "label": f"input {i} (-)",
            "S1": s1,
            "S1_conf": 0.02,
            "ST": s1 + 0.01,
            "ST_conf": 0.01,
        }
        for stage, stat in (("drawpoint", "p80_m"), ("sag_feed", "p80_m"))
        for i, s1 in enumerate((0.6, 0.3, 0.05))
    ]
    sensitivity_chart(pd.DataFrame(rows), tmp_path / "s.png", title="Sobol")
    axes = keep_figure[0].axes
    assert len(axes) == 2 and "Sobol index" in axes[0].get_xlabel()
    assert [t.get_text() for t in axes[0].get_yticklabels()] == ["input 2 (-)", "input 1 (-)", "input 0 (-)"]
    with pytest.raises(ValueError, match="empty"):
        sensitivity_chart(pd.DataFrame(columns=["stage", "statistic"]), tmp_path / "e.png")


def test_a_long_title_is_wrapped_to_fit_the_chart(tmp_path, psds, keep_figure):
    grid, passing, _ = psds
    windows = [(k, passing[k]) for k in ("drawpoint 0–6 mo", "drawpoint 6–12 mo")]
    title = "Illustrative mid-depth porphyry block cave (default example): drawpoint PSD vs draw time"
    drawpoint_vs_time_chart(grid.upper_m, passing["primary"], windows, tmp_path / "t.png", title=title)
    shown = keep_figure[-1].axes[0].get_title()
    assert shown.replace("\n", " ") == title and max(len(line) for line in shown.split("\n")) <= 80
