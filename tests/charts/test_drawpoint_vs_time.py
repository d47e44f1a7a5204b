"""The ``drawpoint_vs_time`` rule's chart from its files (cavefrag.charts.drawpoint_vs_time): every
curve read from its CSV and labelled, measured sets marked synthetic where they are, bands optional."""

from __future__ import annotations

import logging

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pandas as pd
import pytest

from cavefrag.charts.drawpoint_vs_time import drawpoint_vs_time_job
from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import write_psd_csv
from cavefrag.hybrid.measured import SYNTHETIC_MARK, write_measured_psd
from tests.charts.helpers import PSD_PIXELS, assert_png

WINDOWS = ["00-06mo", "06-12mo"]
LOG = logging.getLogger("cavefrag.tests.drawpoint_vs_time")


@pytest.fixture
def files(tmp_path, grid):
    """PSD CSVs of the primary, each window's drawpoint and ξ = 1 product, two measured sets (the second
    synthetic) and a bands CSV."""
    retained = {
        "primary": psd.rosin_rammler(grid, 0.6, 1.1),
        **{f"drawpoint{k}": psd.rosin_rammler(grid, 0.45 - 0.1 * k, 1.0) for k in range(2)},
        **{f"xi{k}": psd.rosin_rammler(grid, 0.12 - 0.05 * k, 0.9) for k in range(2)},
    }
    for name, values in retained.items():
        write_psd_csv(tmp_path / f"{name}.csv", grid, values)
    sieves = np.geomspace(1.5, 0.01, 7)
    for k in range(2):
        passing = psd.passing_at(grid, retained[f"drawpoint{k}"], sieves)
        comments = [f"{SYNTHETIC_MARK} for the test"] if k else []
        write_measured_psd(tmp_path / f"measured{k}.csv", sieves, passing, comments)
    passing = psd.passing(retained["primary"])
    band = {"size_m": grid.upper_m, "passing_p5": 0.9 * passing, "passing_p95": np.minimum(1.1 * passing, 1)}
    stages = ("drawpoint", "primary")
    bands = [pd.DataFrame({"window": w, "stage": stage, **band}) for w in WINDOWS for stage in stages]
    pd.concat(bands).to_csv(tmp_path / "bands.csv", index=False)
    return tmp_path, retained


def chart(folder, bands, keep_figure, log=LOG):
    path = drawpoint_vs_time_job(
        folder / "primary.csv",
        [folder / f"drawpoint{k}.csv" for k in range(2)],
        [folder / f"xi{k}.csv" for k in range(2)],
        [folder / f"measured{k}.csv" for k in range(2)],
        bands,
        windows=WINDOWS,
        measured_windows=WINDOWS,
        band_samples=32,
        description="Test mine",
        chart=folder / "charts" / "fig6.png",
        log=log,
    )
    (ax,) = keep_figure[-1].axes
    return path, ax


@pytest.mark.slow
@pytest.mark.parametrize("with_bands", [True, False], ids=["bands", "no bands"])
def test_every_curve_is_read_and_labelled(files, grid, keep_figure, caplog, with_bands):
    caplog.set_level(logging.INFO, logger=LOG.name)
    folder, retained = files
    path, ax = chart(folder, folder / "bands.csv" if with_bands else None, keep_figure)
    assert path == folder / "charts" / "fig6.png"
    assert_png(path, PSD_PIXELS)
    lines = {line.get_label(): line for line in ax.get_lines()}
    expected = ["primary", "drawpoint 00-06mo", "drawpoint 06-12mo", "ξ = 1, 00-06mo", "ξ = 1, 06-12mo",
                "measured 00-06mo", "synthetic measured 06-12mo"]  # fmt: skip
    assert list(lines) == expected
    np.testing.assert_allclose(lines["ξ = 1, 06-12mo"].get_ydata(), 100.0 * psd.passing(retained["xi1"]))
    assert ax.get_title() == "Test mine: drawpoint PSD vs draw time"
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert ("P5–P95 band (64 samples)" in legend) is with_bands
    assert len(ax.collections) == (3 if with_bands else 0)  # two windows and the primary
    assert caplog.records[-1].getMessage() == "charted 2 windows, 2 measured sets"


def test_a_window_without_its_file_is_refused(files, keep_figure):
    folder, _ = files
    with pytest.raises(ValueError):
        drawpoint_vs_time_job(
            folder / "primary.csv", [folder / "drawpoint0.csv"], [], [], None, windows=WINDOWS,
            measured_windows=[], band_samples=1, description="x", chart=folder / "x.png", log=LOG,
        )  # fmt: skip
