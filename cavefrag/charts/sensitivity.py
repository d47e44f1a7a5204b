"""The Sobol sensitivity chart of the uncertainty study: S1 and ST with their confidence intervals."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from cavefrag.charts.common import save_png as _save


def sensitivity_chart(table: Any, path: str | Path, *, title: str = "") -> Path:
    """Sobol first-order (S1) and total (ST) indices with their confidence intervals, one panel per
    forecast (``table``: the rows of :func:`cavefrag.studies.uncertainty.study.sensitivity_table`)."""
    groups = list(table.groupby(["stage", "statistic"], sort=False))
    if not groups:
        raise ValueError("the sensitivity table is empty")
    names = {
        "p80_m": "P80",
        "p50_m": "P50",
        "percent_below_1mm": "% < 1 mm",
        "percent_oversize": "% oversize",
    }
    height = 1.0 + 0.32 * max(len(g) for _, g in groups)
    fig, axes = plt.subplots(
        1, len(groups), figsize=(4.2 * len(groups), height), sharey=True, constrained_layout=True
    )
    axes = np.atleast_1d(axes)
    order = groups[0][1].sort_values("ST")["label"].tolist()
    for ax, ((stage, statistic), rows) in zip(axes, groups, strict=True):
        rows = rows.set_index("label").loc[order]
        y = np.arange(len(order))
        ax.barh(
            y + 0.2, rows["ST"], height=0.38, xerr=rows["ST_conf"], color="C0", label="total ST", capsize=2
        )
        ax.barh(
            y - 0.2,
            rows["S1"],
            height=0.38,
            xerr=rows["S1_conf"],
            color="C1",
            label="first-order S1",
            capsize=2,
        )
        ax.set_yticks(y, order)
        ax.set_xlim(left=min(0.0, float(np.nanmin(rows["S1"] - rows["S1_conf"]))))
        window = rows["window"].iloc[0]
        ax.set_title(
            f"{stage.replace('_', ' ')} {names.get(statistic, statistic)}, {window}", fontsize="medium"
        )
        ax.set_xlabel("Sobol index (share of the variance, -)")
        ax.axvline(0.0, color="black", lw=0.8)
        ax.grid(True, axis="x", alpha=0.3)
    axes[0].legend(loc="lower right", fontsize="small")
    if title:
        fig.suptitle(title)
    return _save(fig, path)
