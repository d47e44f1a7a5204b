"""Fixtures of the chart tests: no figure left open, and a spy on the figures the charts save (the PNG
checks are in ``tests/charts/helpers.py``)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pytest

from cavefrag.charts import psd as psd_charts
from cavefrag.charts import sections, sensitivity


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
