"""The frictional work of every element of a cave draw (J, by id) as a CSV table: its path in the
draw folder, its columns (units in the names), writer and reader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from cavefrag.cave.history_file import WORK_FIELDS

WORK_TABLE = "energy/element_work.csv"
"""The table's path in the draw folder."""
WORK_COLUMNS = ("id", *WORK_FIELDS)
"""The table's columns: the element id and its work per channel (J)."""


def write_work_table(path: Path, table: pd.DataFrame) -> None:
    """The per-element work (J) as CSV, units in the column names."""
    path.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(path, index=False, float_format="%.17g")


def read_work_table(path: Path) -> pd.DataFrame:
    """The table of :func:`write_work_table`; ValueError naming missing columns."""
    if not Path(path).exists():
        raise ValueError(f"{path} is missing: the draw writes it (re-run the draw)")
    table = pd.read_csv(path)
    missing = [c for c in WORK_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"{path}: missing columns {missing}")
    return table.astype({"id": np.int64})
