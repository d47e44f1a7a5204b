"""Rule ``forecast`` as a workflow job: the per-drawpoint, per-period forecast and the SAG-feed forecast
from the hybrid prediction's files (``workflow/scripts/forecast.py`` calls it; docs/forecast.md).

Plain arguments: paths, the rule's params, a logger; the rule's named outputs are any mapping of name
→ path (Snakemake's ``snakemake.output`` is one).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.cave.schedule import DrawSchedule
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_dataframe_csv, write_json
from cavefrag.hybrid.forecast import (
    KG_PER_T,
    columns_description,
    drawpoint_forecast,
    long_table,
    sag_feed_table,
)
from cavefrag.hybrid.precision import three_digits
from cavefrag.hybrid.windows import Window, reporting_windows

Outputs = Mapping[str, str | Path]
"""The rule's named outputs: ``drawpoints``, ``long``, ``columns``, ``sag_feed`` → path."""

MASS_TOLERANCE = 1e-9
"""Largest relative difference of a period's tonnes between the drawpoint PSDs and the drawn elements."""


def check_period_tonnes(wide: pd.DataFrame, drawn: pd.DataFrame, labels: Sequence[str]) -> None:
    """Each period's tonnes (Σ over drawpoints) against the drawn elements of its window; raise if the
    two files disagree (they come from different runs)."""
    for k, label in enumerate(labels):
        table_t = math.fsum(wide.loc[wide["period"] == label, "tonnes_t"])
        drawn_t = math.fsum(drawn.loc[drawn["window"] == k, "mass_kg"]) / KG_PER_T
        if not abs(table_t - drawn_t) <= MASS_TOLERANCE * max(drawn_t, 1.0):
            raise ValueError(
                f"period {label}: the drawpoint PSDs hold {table_t:.6g} t, the drawn elements "
                f"{drawn_t:.6g} t: cave/drawpoint_psds.csv and drawn_elements.csv are from different runs"
            )


def scheduled_tonnes(schedule: DrawSchedule, windows: Sequence[Window]) -> NDArray[np.float64]:
    """Tonnes (periods, drawpoints) each drawpoint's plan draws in each period (mine months: the
    schedule's DEM months less its warm-up)."""
    w = schedule.warm_up_months
    return (
        np.array(
            [
                [p.kg_at(w + win.end_month) - p.kg_at(w + win.start_month) for p in schedule.plans]
                for win in windows
            ]
        )
        / KG_PER_T
    )


def check_scheduled_tonnes(wide: pd.DataFrame, element_t: float) -> float:
    """The largest |drawn − scheduled| tonnes of any drawpoint and period; raise when one is more than
    ``element_t`` (the largest drawn element) apart: each element counts in the period its middle falls
    in (:mod:`cavefrag.cave.draw_log`), so a drawpoint that kept to its schedule is within one."""
    gap = (wide["tonnes_t"] - wide["scheduled_t"]).abs()
    worst = wide.loc[gap.idxmax()]
    if gap.max() > element_t:
        raise ValueError(
            f"{worst['drawpoint']} {worst['period']}: drew {worst['tonnes_t']:.6g} t, the schedule "
            f"{worst['scheduled_t']:.6g} t: more than one element ({element_t:.3g} t) apart"
        )
    return float(gap.max())


def period_summary(wide: pd.DataFrame, label: str) -> str:
    """One log line of a period: its tonnes, the coarsest drawpoint by P80, total oversize tonnes (to
    the digits of the written tables, :func:`printed`)."""
    rows = wide[wide["period"] == label]
    drew = rows[rows["tonnes_t"] > 0.0]
    if drew.empty:
        return f"period {label}: nothing drawn"
    coarsest = drew.loc[drew["p80_m"].idxmax()]
    tonnes = three_digits("tonnes_t", rows["tonnes_t"].sum())
    p80_mm = 1000.0 * three_digits("p80_m", coarsest["p80_m"])
    oversize = three_digits("oversize_t", float(np.nansum(rows["oversize_t"])))
    return (
        f"period {label}: {tonnes:g} t from {len(drew)} drawpoint(s); coarsest {coarsest['drawpoint']} "
        f"P80 {p80_mm:.0f} mm; oversize {oversize:g} t"
    )


PRINTED_COLUMNS = (
    "tonnes_t", "scheduled_t", "p50_m", "p80_m", "p80_m_p05", "p80_m_p95", "percent_below_1mm",
    "percent_oversize", "percent_oversize_p05", "percent_oversize_p95", "oversize_t",
    "oversize_fragments_per_kt", "mean_height_of_draw_m",
)  # fmt: skip
"""The figures of the written tables: 3 significant digits, percentages also to 0.01 pp
(:func:`cavefrag.hybrid.precision.three_digits`). No per-drawpoint error is estimated, and a period's
tonnes are known to about one element (tens of tonnes); the full values stay in the returned table."""


def printed(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with its :data:`PRINTED_COLUMNS` to the digits they have (NaN stays NaN)."""
    out = table.copy()
    for name in PRINTED_COLUMNS:
        if name in out:
            out[name] = [three_digits(name, float(v)) for v in out[name]]
    return out


def forecast_job(
    drawpoint_psds: str | Path,
    drawn_elements: str | Path,
    draw_log: str | Path,
    sag_feed: Sequence[str | Path],
    bands: str | Path | None,
    params: Mapping[str, Any],
    outputs: Outputs,
    log: logging.Logger,
) -> pd.DataFrame:
    """Rule ``forecast``: write ``drawpoints`` (the wide table), ``long`` (its tidy form), ``columns``
    (its columns' units and meanings) and ``sag_feed`` (one PSD CSV per window of
    ``params["report_months"]``, in order); return the wide table. ``params`` also holds the keys of
    :func:`cavefrag.hybrid.forecast.drawpoint_forecast` and the DEM's ``settle`` and ``draw`` params
    (its schedule); ``bands`` is the uncertainty study's ``drawpoint_bands.csv`` or None."""
    windows = reporting_windows(params["report_months"])
    labels = [w.label for w in windows]
    drawn = pd.read_csv(drawn_elements)
    schedule = CaveSetup.from_config(params["settle"], params["draw"]).schedule
    wide = drawpoint_forecast(
        pd.read_csv(drawpoint_psds),
        drawn,
        pd.read_csv(draw_log),
        windows,
        params,
        scheduled_tonnes(schedule, windows),
        None if bands is None else pd.read_csv(bands),
    )
    check_period_tonnes(wide, drawn, labels)
    gap_t = check_scheduled_tonnes(wide, float(drawn["mass_kg"].max()) / KG_PER_T)
    log.info(
        "drawn against scheduled tonnes (%s): at most %.3g t apart in any drawpoint and period",
        schedule.source,
        gap_t,
    )
    write_dataframe_csv(outputs["drawpoints"], printed(wide), float_format=None)
    write_dataframe_csv(outputs["long"], long_table(printed(wide)), float_format=None)
    write_json(outputs["columns"], columns_description())
    feed = sag_feed_table([read_psd_csv(p) for p in sag_feed], windows, params["oversize_m"])
    write_dataframe_csv(outputs["sag_feed"], printed(feed), float_format=None)
    for label in labels:
        log.info("%s", period_summary(wide, label))
    return wide


__all__ = [
    "PRINTED_COLUMNS",
    "check_period_tonnes",
    "check_scheduled_tonnes",
    "forecast_job",
    "period_summary",
    "printed",
    "scheduled_tonnes",
]
