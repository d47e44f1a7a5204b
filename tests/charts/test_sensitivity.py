"""The Sobol sensitivity chart (cavefrag.charts.sensitivity)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import pytest

from cavefrag.charts.sensitivity import sensitivity_chart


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
