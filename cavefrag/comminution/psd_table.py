"""A PSD as a CSV table: ``size_m, retained, passing`` (class upper size in m, fractions of mass)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from cavefrag.comminution import psd
from cavefrag.core.files import atomic_write_text

PSD_COLUMNS = ("size_m", "retained", "passing")


def write_psd_csv(path: str | Path, grid: psd.SizeGrid, retained: np.ndarray) -> None:
    """Write one PSD as ``size_m, retained, passing`` (class upper size in m, fractions of mass)."""
    checked = psd.check_psd(retained, f"PSD for {path}")
    frame = pd.DataFrame(
        {"size_m": grid.upper_m, "retained": checked, "passing": psd.passing(checked)},
        columns=PSD_COLUMNS,
    )
    atomic_write_text(path, frame.to_csv(index=False, float_format="%.17g"))


def read_psd_csv(path: str | Path) -> tuple[psd.SizeGrid, np.ndarray]:
    """Read a PSD CSV written by :func:`write_psd_csv`; check columns and normalisation."""
    frame = pd.read_csv(path)
    missing = [c for c in PSD_COLUMNS if c not in frame.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {missing}; expected {list(PSD_COLUMNS)}")
    grid = psd.SizeGrid(frame["size_m"].to_numpy(float))
    return grid, psd.check_psd(frame["retained"].to_numpy(float), str(path))
