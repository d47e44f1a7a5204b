"""Speed against accuracy: errors against a fine reference, the Pareto front, the cheapest setting
within budget, and the chart of error against wall time (docs/design.md §10).

A study table has one row per setting with the columns ``knob, value, is_default, is_reference,
wall_time_s`` and one column per error. :data:`BUDGETED` names, per study, the errors a default is
held to and the budget key of each; ``budget_ratio`` is the largest error/budget of a row (≤ 1 is
within budget).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution import psd

BUDGETED: dict[str, dict[str, str]] = {
    "shear_cell": {"omega_hat_error": "omega_hat"},
    "cave": {"p50_error": "p50_p80", "p80_error": "p50_p80", "passing_error_pp": "passing_pp"},
    "comminution": {"p50_error": "p50_p80", "p80_error": "p50_p80", "passing_error_pp": "passing_pp"},
}
"""Error column → budget key (config ``speed_accuracy.budget``) of each study."""

RATIO_FLOOR = 1.0e-3
"""Error/budget drawn at this value when it is smaller (the reference itself is 0) on the log axis."""

COST_TIE = 0.10
"""A default within budget is kept unless a setting within budget is more than this fraction cheaper:
single timings of a setting scatter by about this much from run to run on a shared machine."""

FINES_SIZE_M = 1.0e-3
"""The 'fines' sieve of the PSD figures (1 mm)."""


def relative_error(value: ArrayLike, reference: float) -> NDArray[np.float64]:
    """|value/reference − 1|; NaN where the reference is 0 or not finite."""
    value = np.asarray(value, dtype=float)
    if not np.isfinite(reference) or reference == 0.0:
        return np.full(value.shape, np.nan)
    return np.abs(value / reference - 1.0)


def psd_errors(
    grid: psd.SizeGrid, retained: ArrayLike, reference_grid: psd.SizeGrid, reference: ArrayLike
) -> dict[str, float]:
    """Errors of one PSD against a reference PSD, on the reference's sieves.

    ``p50_error``/``p80_error`` are relative; ``passing_error_pp`` is the largest difference of
    cumulative passing over the reference grid's sieves (percentage points; a PSD on another grid is
    interpolated onto them as :func:`cavefrag.comminution.psd.passing_at` does); ``fines_error_pp``
    is the difference at 1 mm (percentage points).
    """
    ref = psd.summary_statistics(reference_grid, reference)
    own = psd.summary_statistics(grid, retained)
    on_ref = np.array([psd.passing_at(grid, retained, s) for s in reference_grid.upper_m])
    ref_passing = psd.passing(np.asarray(reference, dtype=float))
    return {
        "p50_error": float(relative_error(own["p50_m"], ref["p50_m"])),
        "p80_error": float(relative_error(own["p80_m"], ref["p80_m"])),
        "passing_error_pp": float(100.0 * np.max(np.abs(on_ref - ref_passing))),
        "fines_error_pp": float(abs(own["percent_below_1mm"] - ref["percent_below_1mm"])),
    }


PSD_ERRORS = ("p50_error", "p80_error", "passing_error_pp", "fines_error_pp")
"""The error columns of :func:`psd_errors`, in table order."""


def worst_window_errors(
    grid: psd.SizeGrid, psds: ArrayLike, reference_grid: psd.SizeGrid, reference: ArrayLike
) -> dict[str, float]:
    """Each error of :func:`psd_errors` as its largest over the rows (reporting windows) of two
    (windows, classes) PSD arrays."""
    errors = [psd_errors(grid, own, reference_grid, ref) for own, ref in zip(psds, reference, strict=True)]
    return {name: max(e[name] for e in errors) for name in PSD_ERRORS}


def budget_ratio(table: pd.DataFrame, study: str, budget: Mapping[str, float]) -> pd.Series:
    """Largest error/budget of each row over the study's budgeted errors (NaN errors count as 0)."""
    ratios = [table[column].fillna(0.0) / float(budget[key]) for column, key in BUDGETED[study].items()]
    return pd.concat(ratios, axis=1).max(axis=1)


def pareto_front(cost: ArrayLike, error: ArrayLike) -> NDArray[np.bool_]:
    """True for the settings no other setting beats on both cost and error (ties kept)."""
    cost, error = np.asarray(cost, dtype=float), np.asarray(error, dtype=float)
    better_or_equal = (cost[None, :] <= cost[:, None]) & (error[None, :] <= error[:, None])
    strictly = (cost[None, :] < cost[:, None]) | (error[None, :] < error[:, None])
    return ~np.any(better_or_equal & strictly, axis=1)


def annotate(table: pd.DataFrame, study: str, budget: Mapping[str, float]) -> pd.DataFrame:
    """The table with ``budget_ratio``, ``within_budget``, ``pareto`` (per knob) and ``chosen`` added:
    per knob the cheapest setting within budget, or the default when it is within budget and costs
    at most :data:`COST_TIE` more than that one."""
    out = table.copy()
    out["budget_ratio"] = budget_ratio(out, study, budget)
    out["within_budget"] = out["budget_ratio"] <= 1.0
    out["pareto"] = False
    out["chosen"] = False
    for _, rows in out.groupby("knob", sort=False):
        out.loc[rows.index, "pareto"] = pareto_front(rows["wall_time_s"], rows["budget_ratio"])
        ok = rows[rows["within_budget"]]
        if len(ok):
            cheapest = ok["wall_time_s"].idxmin()
            default = ok[ok["is_default"]]
            keep = (
                len(default)
                and default["wall_time_s"].iloc[0] <= (1.0 + COST_TIE) * ok.loc[cheapest, "wall_time_s"]
            )
            out.loc[default.index[0] if keep else cheapest, "chosen"] = True
    return out


def speed_accuracy_chart(
    table: pd.DataFrame, labels: Mapping[str, str], title: str, path: str | Path
) -> None:
    """One log–log panel per knob: error/budget against wall time, Pareto front, budget, default.

    ``table`` is :func:`annotate`'s output; ``labels`` maps knob → axis label (with unit).
    """
    knobs = list(dict.fromkeys(table["knob"]))
    cols = min(3, len(knobs))
    rows_n = int(np.ceil(len(knobs) / cols))
    fig, axes = plt.subplots(
        rows_n, cols, figsize=(4.6 * cols, 3.9 * rows_n), squeeze=False, constrained_layout=True
    )
    for ax, knob in zip(axes.flat, knobs, strict=False):
        rows = table[table["knob"] == knob].sort_values("wall_time_s")
        ratio = np.maximum(rows["budget_ratio"].to_numpy(), RATIO_FLOOR)
        wall = rows["wall_time_s"].to_numpy()
        ax.loglog(wall, ratio, "o", color="0.5", ms=5)
        front = rows["pareto"].to_numpy()
        ax.loglog(wall[front], ratio[front], "-", color="tab:blue", lw=1.5, label="Pareto front")
        for x, y, value in zip(wall, ratio, rows["value"], strict=True):
            ax.annotate(f"{value:g}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
        default = rows["is_default"].to_numpy()
        ax.loglog(
            wall[default], ratio[default], "o", mfc="none", mec="tab:red", ms=12, mew=2, label="default"
        )
        chosen = rows["chosen"].to_numpy()
        ax.loglog(wall[chosen], ratio[chosen], "*", color="tab:green", ms=12, label="cheapest within budget")
        reference = rows["is_reference"].to_numpy()
        ax.loglog(wall[reference], ratio[reference], "v", color="k", ms=8, label="reference")
        ax.axhline(1.0, color="tab:red", ls="--", lw=1, label="budget")
        low, high = float(wall.min()), float(wall.max())
        middle = np.sqrt(low * high)
        span = max(np.sqrt(high / low), 1.6)  # at least a factor 2.5 across, so ticks never crowd
        ax.set_xlim(middle / span / 1.15, middle * span * 1.15)
        ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_title(labels.get(knob, knob), fontsize=10)
        ax.set_xlabel("wall time of the setting (s)")
        ax.set_ylabel("error / budget (-)")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(knobs) :]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7, loc="best")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def benchmark_seconds(paths: list[str] | tuple[str, ...]) -> float:
    """Total wall time (s) of the Snakemake ``benchmark:`` files of a chain of rules (column ``s``)."""
    return float(sum(pd.read_csv(path, sep="\t")["s"].iloc[-1] for path in paths))


def defaults_table(
    tables: Mapping[str, pd.DataFrame], labels: Mapping[str, Mapping[str, str]]
) -> pd.DataFrame:
    """Per study and knob: the default value with its error/budget and wall time, the cheapest value
    within budget with its own, and the reference value (tables are :func:`annotate`'s output)."""
    rows = []
    for study, table in tables.items():
        for knob, group in table.groupby("knob", sort=False):
            default = group[group["is_default"]].iloc[0]
            chosen = group[group["chosen"]]
            best = chosen.iloc[0] if len(chosen) else None
            rows.append(
                {
                    "study": study,
                    "knob": knob,
                    "label": labels[study].get(knob, knob),
                    "default": default["value"],
                    "default_budget_ratio": default["budget_ratio"],
                    "default_wall_time_s": default["wall_time_s"],
                    "cheapest_within_budget": best["value"] if best is not None else float("nan"),
                    "cheapest_budget_ratio": best["budget_ratio"] if best is not None else float("nan"),
                    "cheapest_wall_time_s": best["wall_time_s"] if best is not None else float("nan"),
                    "reference": group[group["is_reference"]].iloc[0]["value"],
                    "reference_wall_time_s": group[group["is_reference"]].iloc[0]["wall_time_s"],
                }
            )
    return pd.DataFrame(rows)
