"""The per-drawpoint, per-period forecast (cavefrag.hybrid.forecast): the drawpoint names, the fragment
count against its closed form, the height of draw against a hand-computed draw, a drawpoint that drew
nothing, and the long table and column description from the one COLUMNS table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cavefrag.comminution import psd
from cavefrag.hybrid.forecast import (
    BAND_COLUMNS,
    COLUMNS,
    KEY_COLUMNS,
    column_tonnes_per_m,
    columns_description,
    drawpoint_forecast,
    drawpoint_name,
    heights_of_draw,
    long_table,
    mean_heights_of_draw,
    oversize_fragments_per_kt,
    oversize_weights,
    sag_feed_table,
)
from cavefrag.hybrid.windows import reporting_windows

GRID = psd.sieve_series(4.0, 0.01, ratio=2.0)  # 4, 2, 1, 0.5, … m
PARAMS = {
    "rock_density_kg_m3": 2700.0,
    "bulk_porosity": 0.35,
    "oversize_m": 1.5,
    "fragment_shape_factor": 0.524,
    "spacing_x_m": 10.0,
    "spacing_y_m": 20.0,
}


def test_drawpoint_names():
    assert [drawpoint_name(k) for k in (0, 1, 9, 99)] == ["DP01", "DP02", "DP10", "DP100"]
    assert drawpoint_name(np.int64(3)) == "DP04"
    for bad in (-1, 1.0, True, "0"):
        with pytest.raises(ValueError, match="drawpoint index"):
            drawpoint_name(bad)


def test_one_class_above_oversize_gives_the_closed_form_count():
    retained = np.zeros(GRID.n)
    retained[0] = 1.0  # the class 2–4 m, wholly above 1.5 m
    d = np.sqrt(2.0 * 4.0)
    count = oversize_fragments_per_kt(GRID, retained, 1.5, 2700.0, 0.4)
    assert count == pytest.approx(1e6 / (2700.0 * 0.4 * d**3), rel=1e-12)
    # flatter fragments (smaller k_v): more of them in the same tonnes
    assert oversize_fragments_per_kt(GRID, retained, 1.5, 2700.0, 0.2) == pytest.approx(2.0 * count)
    below = np.zeros(GRID.n)
    below[2] = 1.0  # 0.5–1 m
    assert oversize_fragments_per_kt(GRID, below, 1.5, 2700.0, 0.4) == 0.0


def test_the_straddling_class_counts_its_part_above_oversize():
    share, size = oversize_weights(GRID, 1.5)  # class 1 (1–2 m) straddles 1.5 m
    assert share[0] == 1.0 and np.all(share[2:] == 0.0)
    assert share[1] == pytest.approx(np.log(2.0 / 1.5) / np.log(2.0))
    assert size[1] == pytest.approx(np.sqrt(1.5 * 2.0)) and size[0] == pytest.approx(np.sqrt(8.0))
    retained = psd.rosin_rammler(GRID, 0.6, 1.2)
    percent_oversize = psd.summary_statistics(GRID, retained, 1.5)["percent_oversize"]
    assert retained @ share == pytest.approx(percent_oversize / 100.0, rel=1e-12)


def test_height_of_draw_by_hand():
    # drawpoint 0 draws 1000 t (warm-up), then 2000 t and 1000 t; drawpoint 1 draws 3000 t once
    log = pd.DataFrame(
        {
            "id": [5, 1, 2, 7],
            "drawpoint": [0, 0, 1, 0],
            "step": [10, 20, 20, 30],
            "mass_kg": [1e6, 2e6, 3e6, 1e6],
        }
    )
    per_m = column_tonnes_per_m(10.0, 20.0, 2000.0, 0.5)
    assert per_m == pytest.approx(200.0)  # t per metre of column
    hod = heights_of_draw(log, per_m)
    assert hod.loc[5] == pytest.approx(500.0 / 200.0)  # half of its own 1000 t
    assert hod.loc[1] == pytest.approx((1000.0 + 1000.0) / 200.0)
    assert hod.loc[7] == pytest.approx((3000.0 + 500.0) / 200.0)
    assert hod.loc[2] == pytest.approx(1500.0 / 200.0)
    drawn = pd.DataFrame(
        {"id": [1, 7, 2], "drawpoint": [0, 0, 1], "mass_kg": [2e6, 1e6, 3e6], "window": [0, 0, 0]}
    )
    mean = mean_heights_of_draw(drawn, hod, 2, 2)
    # the continuous stream's mean over tonnes 1000–4000 of drawpoint 0: 2500 t
    assert mean[0, 0] == pytest.approx(2500.0 / 200.0)
    assert mean[0, 1] == pytest.approx(7.5)
    assert np.isnan(mean[1]).all()
    with pytest.raises(ValueError, match="not in the draw log"):
        mean_heights_of_draw(drawn.assign(id=[1, 7, 99]), hod, 2, 2)


def psd_table(masses):
    """A drawpoint PSD table of two windows × len(masses[0]) drawpoints (mass 0: NaN retained)."""
    rows = []
    for label, window in zip(("00-06mo", "06-12mo"), masses, strict=True):
        for dp, mass in enumerate(window):
            retained = psd.rosin_rammler(GRID, 0.4 + 0.2 * dp, 1.0) if mass else np.full(GRID.n, np.nan)
            rows.append(
                pd.DataFrame(
                    {
                        "window": label,
                        "drawpoint": dp,
                        "mass_kg": mass,
                        "size_m": GRID.upper_m,
                        "retained": retained,
                    }
                )
            )
    return pd.concat(rows, ignore_index=True)


def forecast_case(masses, bands=None):
    windows = reporting_windows([6, 12])
    table = psd_table(masses)
    drawn = pd.DataFrame(
        [
            {"id": 10 * k + dp, "drawpoint": dp, "mass_kg": m, "window": k}
            for k, window in enumerate(masses)
            for dp, m in enumerate(window)
            if m
        ]
    )
    log = drawn[["id", "drawpoint", "mass_kg"]].assign(step=drawn["window"] * 100)
    return drawpoint_forecast(table, drawn, log, windows, PARAMS, np.array(masses) / 1000.0, bands)


def test_the_wide_table():
    masses = [[2.5e6, 1.25e6, 0.0], [1e6, 0.0, 3e6]]
    wide = forecast_case(masses)
    assert list(wide.columns) == [c.name for c in COLUMNS]
    assert wide["drawpoint"].tolist() == ["DP01", "DP02", "DP03"] * 2
    assert wide["period_start_month"].tolist() == [0.0] * 3 + [6.0] * 3
    for k, label in enumerate(("00-06mo", "06-12mo")):
        assert wide.loc[wide["period"] == label, "tonnes_t"].sum() == sum(masses[k]) / 1000.0
    assert np.allclose(
        wide["oversize_t"], wide["tonnes_t"] * wide["percent_oversize"] / 100.0, equal_nan=True
    )
    empty = wide[wide["tonnes_t"] == 0.0]
    assert len(empty) == 2
    assert wide["scheduled_t"].tolist() == [m / 1000.0 for window in masses for m in window]
    quantities = [c.name for c in COLUMNS if c.name not in (*KEY_COLUMNS, "tonnes_t", "scheduled_t")]
    assert empty[quantities].isna().all().all()
    drew = wide[wide["tonnes_t"] > 0.0]
    figures = [name for name in quantities if name not in BAND_COLUMNS]
    assert drew[figures].notna().all().all() and wide[list(BAND_COLUMNS)].isna().all().all()
    expected = psd.summary_statistics(GRID, psd.rosin_rammler(GRID, 0.6, 1.0), 1.5)
    row = wide.iloc[1]
    assert row["p80_m"] == pytest.approx(expected["p80_m"], rel=1e-12)
    assert row["percent_oversize"] == pytest.approx(expected["percent_oversize"], rel=1e-12)
    per_m = column_tonnes_per_m(10.0, 20.0, 2700.0, 0.35)
    assert wide.iloc[3]["mean_height_of_draw_m"] == pytest.approx((2500.0 + 500.0) / per_m)


def test_the_bands_join_their_drawpoint_and_period():
    masses = [[2.5e6, 1.25e6, 0.0], [1e6, 0.0, 3e6]]
    bands = pd.DataFrame(
        {"drawpoint": ["DP02", "DP01"], "period": ["00-06mo", "06-12mo"]}
        | {name: [0.1 * (j + 1), 0.2 * (j + 1)] for j, name in enumerate(BAND_COLUMNS)}
    )
    wide = forecast_case(masses, bands)
    assert wide.loc[1, list(BAND_COLUMNS)].tolist() == pytest.approx([0.1, 0.2, 0.3, 0.4])
    assert wide.loc[3, list(BAND_COLUMNS)].tolist() == pytest.approx([0.2, 0.4, 0.6, 0.8])
    assert wide.drop(index=[1, 3])[list(BAND_COLUMNS)].isna().all().all()
    with pytest.raises(ValueError, match="lack column"):
        forecast_case(masses, bands.drop(columns="p80_m_p95"))


def test_a_bad_drawpoint_table_is_refused():
    table = psd_table([[1e6], [1e6]])
    windows = reporting_windows([6, 12])
    none, planned = pd.DataFrame(), np.zeros((2, 1))
    with pytest.raises(ValueError, match="windows"):
        drawpoint_forecast(table, none, none, reporting_windows([6]), PARAMS, planned)
    with pytest.raises(ValueError, match="column"):
        drawpoint_forecast(table.drop(columns="mass_kg"), none, none, windows, PARAMS, planned)


def test_long_table_and_column_description_come_from_columns():
    wide = forecast_case([[2e6, 0.0], [1e6, 1e6]])
    tidy = long_table(wide)
    quantities = [c for c in COLUMNS if c.name not in KEY_COLUMNS]
    assert len(tidy) == len(wide) * len(quantities)
    p80 = tidy[(tidy["quantity"] == "p80") & (tidy["drawpoint"] == "DP02") & (tidy["period"] == "06-12mo")]
    assert p80["unit"].tolist() == ["m"] and p80["value"].iloc[0] == wide.iloc[3]["p80_m"]
    described = columns_description()
    assert list(described) == [c.name for c in COLUMNS]
    assert described["oversize_fragments_per_kt"]["unit"] == "1/kt"


def test_sag_feed_table():
    windows = reporting_windows([6, 12])
    feeds = [(GRID, psd.rosin_rammler(GRID, x50, 1.0)) for x50 in (0.1, 0.2)]
    table = sag_feed_table(feeds, windows, 1.5)
    assert table["period"].tolist() == ["00-06mo", "06-12mo"]
    assert table["p80_m"].iloc[1] == pytest.approx(psd.summary_statistics(GRID, feeds[1][1])["p80_m"])
    with pytest.raises(ValueError, match="periods"):
        sag_feed_table(feeds[:1], windows, 1.5)


def test_the_long_table_keeps_the_wide_tables_row_order():
    wide = pd.DataFrame({c.name: [float(k) for k in range(4)] for c in COLUMNS})
    wide["drawpoint"] = ["DP01", "DP01", "DP02", "DP02"]
    wide["period"] = ["a", "b", "a", "b"]
    tidy = long_table(wide)
    per_row = len(tidy) // len(wide)
    assert tidy["drawpoint"].tolist() == [d for d in wide["drawpoint"] for _ in range(per_row)]
    assert tidy["period"].tolist()[:per_row] == ["a"] * per_row
    assert tidy["quantity"].tolist()[:per_row] == tidy["quantity"].tolist()[per_row : 2 * per_row]
