"""The forecast charts (cavefrag.charts.forecast): the heat map and the drawpoint PSD small multiples
are real PNGs of the expected size with units on their axes, and a bad table is refused."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pandas as pd
import pytest

from cavefrag.charts import forecast as charts
from cavefrag.comminution import psd
from cavefrag.hybrid.forecast import drawpoint_forecast
from cavefrag.hybrid.windows import reporting_windows
from tests.charts.helpers import assert_png

GRID = psd.sieve_series(4.0, 0.001)
PARAMS = {
    "rock_density_kg_m3": 2700.0,
    "bulk_porosity": 0.35,
    "oversize_m": 1.5,
    "fragment_shape_factor": 0.524,
    "spacing_x_m": 15.0,
    "spacing_y_m": 18.0,
}


def tables(n_drawpoints=5, months=(6, 12, 18)):
    """A drawpoint PSD table (drawpoint 1 drew nothing in the second period) and its wide forecast."""
    windows = reporting_windows(months)
    rows, drawn = [], []
    for k, window in enumerate(windows):
        for dp in range(n_drawpoints):
            mass = 0.0 if (dp, k) == (1, 1) else 1e7 * (1 + dp)
            retained = psd.rosin_rammler(GRID, 0.3 + 0.1 * dp, 1.0) if mass else np.full(GRID.n, np.nan)
            rows.append(
                pd.DataFrame(
                    {
                        "window": window.label,
                        "drawpoint": dp,
                        "mass_kg": mass,
                        "size_m": GRID.upper_m,
                        "retained": retained,
                    }
                )
            )
            if mass:
                drawn.append({"id": 100 * k + dp, "drawpoint": dp, "mass_kg": mass, "window": k, "step": k})
    table, elements = pd.concat(rows, ignore_index=True), pd.DataFrame(drawn)
    planned = table.groupby(["window", "drawpoint"], sort=False)["mass_kg"].first().to_numpy() / 1000.0
    scheduled = planned.reshape(len(windows), n_drawpoints)
    return table, drawpoint_forecast(table, elements, elements, windows, PARAMS, scheduled)


def pixels(figsize):
    return (int(150 * figsize[1]), int(150 * figsize[0]))


@pytest.mark.slow
def test_forecast_heatmap(tmp_path, keep_figure, monkeypatch):
    monkeypatch.setattr(charts, "save_png", keep_figure_spy(keep_figure, charts.save_png))
    _, wide = tables()
    path = charts.forecast_heatmap(wide, tmp_path / "heat.png", title="mine")
    assert_png(path, pixels(charts.heatmap_figsize(5, 3)))
    fig = keep_figure[0]
    p80, oversize = fig.axes[:2]
    assert "month" in p80.get_xlabel() and p80.get_ylabel() == "drawpoint"
    assert [t.get_text() for t in p80.get_yticklabels()] == ["DP01", "DP02", "DP03", "DP04", "DP05"]
    assert {ax.get_ylabel() for ax in fig.axes[2:]} == {"P80 (mm)", "oversize (% of mass)"}
    texts = [t.get_text() for t in p80.texts]
    assert len(texts) == 15 and texts.count("–") == 1
    assert texts[0] == f"{1000.0 * wide['p80_m'].iloc[0]:.0f}"
    assert len(oversize.texts) == 15 and p80.get_title() == "P80"


@pytest.mark.slow
def test_forecast_heatmap_writes_each_band_under_its_value(tmp_path, keep_figure, monkeypatch):
    monkeypatch.setattr(charts, "save_png", keep_figure_spy(keep_figure, charts.save_png))
    _, wide = tables()
    wide = wide.assign(p80_m_p05=0.9 * wide["p80_m"], p80_m_p95=1.2 * wide["p80_m"])
    wide = wide.assign(percent_oversize_p05=wide["percent_oversize"] - 1.0)
    wide = wide.assign(percent_oversize_p95=wide["percent_oversize"] + 2.0)
    charts.forecast_heatmap(wide, tmp_path / "heat.png")
    p80, oversize = keep_figure[0].axes[:2]
    first = wide.iloc[0]
    expected = f"{1000 * first['p80_m']:.0f}\n{900 * first['p80_m']:.0f}–{1200 * first['p80_m']:.0f}"
    assert p80.texts[0].get_text() == expected and "P5–P95" in p80.get_title()
    assert (
        oversize.texts[0]
        .get_text()
        .endswith(f"{first['percent_oversize'] - 1.0:.1f}–{first['percent_oversize'] + 2.0:.1f}")
    )
    assert [t.get_text() for t in p80.texts].count("–") == 1  # the empty cell has no band


@pytest.mark.slow
def test_drawpoint_psds_chart(tmp_path, keep_figure, monkeypatch):
    monkeypatch.setattr(charts, "save_png", keep_figure_spy(keep_figure, charts.save_png))
    table, _ = tables()
    path = charts.drawpoint_psds_chart(table, tmp_path / "psds.png")
    assert_png(path, pixels(charts.psds_figsize(5)))
    axes = [ax for ax in keep_figure[0].axes if ax.get_visible()]
    assert len(axes) == 5 and axes[0].get_xscale() == "log"
    assert axes[0].get_ylabel() == "cumulative passing (%)" and axes[-1].get_xlabel() == "size (mm)"
    assert len(axes[1].lines) == 2 and len(axes[0].lines) == 3  # DP02 drew nothing in one period


def keep_figure_spy(saved, original):
    def spy(fig, path):
        saved.append(fig)
        return original(fig, path)

    return spy


def test_figure_sizes_grow_with_the_table():
    assert charts.heatmap_figsize(8, 2)[1] > charts.heatmap_figsize(2, 2)[1]
    assert charts.psds_figsize(5) == (1.0 + 3.2 * 4, 1.0 + 2.8 * 2)


def test_bad_tables_are_refused(tmp_path):
    table, wide = tables(n_drawpoints=2, months=(6,))
    with pytest.raises(ValueError, match=r"lacks column\(s\) \['p80_m'\]"):
        charts.forecast_heatmap(wide.drop(columns="p80_m"), tmp_path / "a.png")
    with pytest.raises(ValueError, match="empty"):
        charts.forecast_heatmap(wide.iloc[:0], tmp_path / "b.png")
    with pytest.raises(ValueError, match="window"):
        charts.drawpoint_psds_chart(table.drop(columns="window"), tmp_path / "c.png")
    assert not any(tmp_path.iterdir())
