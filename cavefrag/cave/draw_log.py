"""The draw log: every drawn element once, with its drawpoint, mass and draw month (mass is the clock).

The draw deck writes, at every extraction event and for every drawpoint that draws, the elements in
its extraction zone (``drawn/dp<k>_<step>.txt``, LIGGGHTS text dumps) just before deleting them. An
element's month is its drawpoint's clock at the element's middle: M_k⁻¹ (:mod:`cavefrag.cave.schedule`)
of the mass the drawpoint drew before it plus half its own, the elements of one batch taken lowest
first. So the mass a drawpoint delivers in a period of its schedule is the scheduled mass within one
element (half of one at each end), though the DEM draws in batches of a whole extraction zone.
The sector clock (M⁻¹ of the sector's mass drawn before a step) gives the month of each sampled frame.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.cave.schedule import DrawSchedule
from cavefrag.cave.setup import DRAWN_COLUMNS
from cavefrag.core.files import write_dataframe_csv
from cavefrag.liggghts.dumps import read_dump_file

_DRAWN_FILE = re.compile(r"^dp(\d+)_(\d+)\.txt$")
DRAW_LOG_COLUMNS = ("id", "drawpoint", "step", "mass_kg", "radius_m", "x_m", "y_m", "z_m", "month")
"""Columns of ``draw_log.csv`` (units in the names; month = DEM month of the element's middle, warm-up
included)."""


@dataclass(frozen=True)
class DrawLog:
    """One row per drawn element, in draw order (step, then drawpoint, then height z, then id)."""

    table: pd.DataFrame
    schedule: DrawSchedule | None = None  # None: a log read back from draw_log.csv (months given)

    @property
    def total_kg(self) -> float:
        return float(self.table["mass_kg"].sum())

    def sector_month_before(self, steps: NDArray[np.int64]) -> NDArray[np.float64]:
        """Sector clock at each step, before that step's extraction: M⁻¹ of the mass drawn earlier."""
        if self.schedule is None:
            raise ValueError("the sector clock needs the draw's schedule")
        by_step = self.table.sort_values("step", kind="stable")
        cumulative = np.concatenate([[0.0], np.cumsum(by_step["mass_kg"].to_numpy())])
        index = np.searchsorted(by_step["step"].to_numpy(), np.asarray(steps), side="left")
        return self.schedule.sector().month_of(cumulative[index])


def read_draw_log(drawn_dir: str | Path, schedule: DrawSchedule) -> DrawLog:
    """Read every ``dp<k>_<step>.txt`` of ``drawn_dir`` into a :class:`DrawLog`.

    Raises ValueError when an element is drawn twice, a drawpoint index is out of range or a file
    does not have the expected columns.
    """
    drawn_dir = Path(drawn_dir)
    rows = []
    for path in sorted(drawn_dir.glob("dp*_*.txt")):
        match = _DRAWN_FILE.match(path.name)
        if match is None:
            continue
        drawpoint, step = int(match.group(1)), int(match.group(2))
        if drawpoint >= schedule.n_drawpoints:
            raise ValueError(f"{path}: drawpoint {drawpoint} but the sector has {schedule.n_drawpoints}")
        for frame in read_dump_file(path, DRAWN_COLUMNS):
            data = frame.columns_of(*DRAWN_COLUMNS)
            batch = pd.DataFrame(data, columns=["id", "radius_m", "mass_kg", "x_m", "y_m", "z_m"])
            batch["drawpoint"], batch["step"] = drawpoint, step
            rows.append(batch)
    columns = [c for c in DRAW_LOG_COLUMNS if c != "month"]
    table = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(columns=columns)
    table = table.astype({"id": np.int64, "drawpoint": np.int64, "step": np.int64})
    table = table.sort_values(["step", "drawpoint", "z_m", "id"], kind="stable").reset_index(drop=True)
    duplicated = table["id"][table["id"].duplicated()]
    if len(duplicated):
        raise ValueError(f"{drawn_dir}: elements drawn more than once: {duplicated.unique()[:10].tolist()}")
    table["month"] = element_months(table, schedule)
    return DrawLog(table[list(DRAW_LOG_COLUMNS)], schedule)


def element_months(table: pd.DataFrame, schedule: DrawSchedule) -> NDArray[np.float64]:
    """Each row's drawpoint clock at the element's middle (rows in draw order: module doc)."""
    months = np.zeros(len(table))
    for drawpoint, rows in table.groupby("drawpoint").groups.items():
        mass = table.loc[rows, "mass_kg"].to_numpy(float)
        middle = np.cumsum(mass) - 0.5 * mass
        months[np.asarray(rows)] = schedule.plans[int(drawpoint)].month_of(middle)
    return months


def write_draw_log(path: str | Path, log: DrawLog) -> None:
    """``draw_log.csv`` (atomic)."""
    write_dataframe_csv(path, log.table)
