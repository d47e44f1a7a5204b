"""Section charts (cavefrag.charts.sections): PNGs for realistic inputs, bad inputs refused."""

from __future__ import annotations

import logging

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest
from matplotlib.colors import LogNorm, to_rgba

from cavefrag.cave.draw_jobs import Snapshot
from cavefrag.charts.sections import ZONE_COLOURS, section_charts, sector_section_chart, zone_shares
from tests.charts.helpers import assert_png, section_pixels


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


@pytest.mark.slow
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


@pytest.mark.slow
def test_sector_section_chart_without_outline(tmp_path, slab):
    x, z, radius, _, _ = slab
    sector_section_chart(x, z, radius, z, tmp_path / "z.png", label="height", unit="m")
    assert_png(tmp_path / "z.png", section_pixels(x, z, radius, None))


@pytest.mark.slow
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


def test_zone_shares_name_every_zone_in_order():
    assert zone_shares([0, 1, 1, 2]) == "plug 25%, shearing 50%, stagnant 25%"
    assert zone_shares([2, 2]) == "plug 0%, shearing 0%, stagnant 100%"


def test_section_charts_draw_the_section_slab_of_each_snapshot(tmp_path, keep_figure, caplog):
    """Elements in a 15 m × 18 m sector; the section is the plane y = 9 m, one element radius thick."""
    caplog.set_level(logging.INFO, logger="cavefrag.tests")
    geometry = {"drawpoints_x": 1, "spacing_x_m": 15.0, "spacing_y_m": 18.0, "opening_m": 5.0,
                "drawbell_depth_m": 6.0, "pillar_margin_m": 1.0, "element_radius_m": 1.0}  # fmt: skip
    rng = np.random.default_rng(4)
    n = 400
    positions = np.column_stack([rng.uniform(0, 15, n), rng.uniform(0, 18, n), rng.uniform(6, 40, n)])
    radius = rng.uniform(0.5, 1.0, n)
    values = {"shear_strain": rng.exponential(0.3, n), "max_octahedral_stress_pa": rng.uniform(1e5, 2e6, n)}
    last = Snapshot(2.5, positions, radius, values)
    codes = np.where(np.arange(n) % 10 == 0, -1, np.arange(n) % 3)  # a tenth without a zone
    zoned = Snapshot(2.25, positions, radius, {"zone": codes})
    paths = {name: tmp_path / f"{name}.png" for name in ("strain", "stress", "zones")}
    section_charts(last, zoned, geometry, "Mine", **paths, log=logging.getLogger("cavefrag.tests"))
    slab = np.abs(positions[:, 1] - 9.0) <= 1.0
    assert 20 < slab.sum() < n - 20
    strain, stress, zones = keep_figure
    assert all(path.is_file() for path in paths.values())
    assert len(strain.axes[0].collections[0].get_array()) == slab.sum()
    drawn_stress = stress.axes[0].collections[0].get_array()
    np.testing.assert_allclose(drawn_stress, values["max_octahedral_stress_pa"][slab] / 1e6)
    zone_rows = slab & (codes >= 0)
    np.testing.assert_array_equal(zones.axes[0].collections[0].get_array(), codes[zone_rows])
    assert strain.axes[0].get_title().startswith("Mine: section through the drawpoints after 2.5 months")
    shares = zone_shares(codes[zone_rows])
    assert zones.axes[0].get_title().replace("\n", " ") == f"Mine: flow zones up to month 2.25 ({shares})"
    assert [r.getMessage() for r in caplog.records] == [
        f"flow zones in the section up to month 2.25: {shares}",
        f"sections of {slab.sum()} elements at month 2.5; VTU of {n} elements",
    ]
