"""Cave convergence: the sector drawpoint PSD of every reporting window of one draw, and its errors
against the knob's reference draw (max over the windows); the study's rule ``speed_accuracy_cave``."""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_dataframe_csv
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.hybrid.rule_params import hybrid_config
from cavefrag.studies.settings import KNOBS, Setting
from cavefrag.studies.speed_accuracy import (
    PSD_ERRORS,
    annotate,
    benchmark_seconds,
    speed_accuracy_chart,
    worst_window_errors,
)

CHART_TITLE = "Cave: drawpoint P50/P80 error / 5 %, passing error / 2 pp (worst window) against wall time"


def cave_table(
    settings: Sequence[Setting],
    grid: psd.SizeGrid,
    window_labels: Sequence[str],
    drawpoint_psds: Sequence[NDArray[np.float64]],
    wall_time_s: Sequence[float],
) -> pd.DataFrame:
    """One row per setting: P50, P80 (m) and % < 1 mm per window, wall time, and each error of
    :func:`cavefrag.studies.speed_accuracy.worst_window_errors` (the largest over the windows).

    ``drawpoint_psds[i]`` is setting i's sector drawpoint PSD per window, (windows, classes).
    """
    rows = []
    for setting, psds, wall in zip(settings, drawpoint_psds, wall_time_s, strict=True):
        row = {
            "knob": setting.knob,
            "value": setting.value,
            "is_default": setting.is_default,
            "is_reference": setting.is_reference,
            "wall_time_s": float(wall),
        }
        for label, retained in zip(window_labels, psds, strict=True):
            for name, value in psd.summary_statistics(grid, retained).items():
                row[f"{name}_{label}"] = value
        rows.append(row)
    table = pd.DataFrame(rows)
    for column in PSD_ERRORS:
        table[column] = np.nan
    for _, group in table.groupby("knob", sort=False):
        ref = drawpoint_psds[int(group[group["is_reference"]].index[0])]
        for i in group.index:
            for column, error in worst_window_errors(grid, drawpoint_psds[i], grid, ref).items():
                table.loc[i, column] = error
    return table


def cave_study_job(
    settings: Sequence[Setting],
    primary: str | Path,
    histories: Sequence[str | Path],
    draw_logs: Sequence[str | Path],
    benchmarks: Sequence[Sequence[str | Path]],
    *,
    mine: Mapping[str, Any],
    ore: Mapping[str, Any],
    cave: Mapping[str, Any],
    report_months: Sequence[float],
    budget: Mapping[str, float],
    table: str | Path,
    chart: str | Path,
    log: logging.Logger,
) -> pd.DataFrame:
    """Rule ``speed_accuracy_cave``: predict every setting's sector drawpoint PSD per window of
    ``report_months`` (with the hybrid ``mine``, ``ore`` and ``cave`` params) from its ``histories`` and
    ``draw_logs`` (one per setting), time it, and write the :func:`cave_table` (annotated against
    ``budget``) to ``table`` and its chart to ``chart``; returns the table.

    ``benchmarks`` = the benchmark TSVs of the settings' settles, draws and histories (a list per rule,
    a file per setting): a setting's wall time is theirs plus its prediction's."""
    mine = dict(mine) | {"report_months": list(report_months)}
    grid, primary_psd = read_psd_csv(primary)
    material = CaveMaterial.from_config(hybrid_config(mine, ore, cave))
    psds, walls, labels = [], [], []
    for k, setting in enumerate(settings):
        t0 = time.perf_counter()
        sector = DrawnSector.from_files(histories[k], draw_logs[k], grid, primary_psd, mine, cave)
        psds.append(sector.predict(material).sector["drawpoint"])
        predict_s = time.perf_counter() - t0
        walls.append(benchmark_seconds([files[k] for files in benchmarks]) + predict_s)
        labels = [w.label for w in sector.windows]
        log.info("%s: %d elements drawn, %.1f s", setting.label, len(sector.drawn), walls[-1])
    result = annotate(cave_table(settings, grid, labels, psds, walls), "cave", budget)
    write_dataframe_csv(table, result)
    labels_of = {knob: spec.label for knob, spec in KNOBS["cave"].items()}
    speed_accuracy_chart(result, labels_of, CHART_TITLE, chart)
    return result
