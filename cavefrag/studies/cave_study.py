"""Cave convergence: the sector drawpoint PSD of every reporting window of one draw, and its errors
against the knob's reference draw (max over the windows)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.comminution import psd
from cavefrag.studies.settings import Setting
from cavefrag.studies.speed_accuracy import PSD_ERRORS, worst_window_errors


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
