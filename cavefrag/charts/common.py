"""Checks and output shared by the chart modules: numeric vectors, labels, PNG files."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

DPI = 150
MM_PER_M = 1000.0
"""Charts show sizes in mm; the code is SI (m) inside and converts only here, at the edge."""


def vector(name: str, values: ArrayLike, length: int | None = None) -> NDArray[np.float64]:
    """``values`` as a non-empty, finite 1-D float array (of ``length`` values when given)."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of numbers: {exc}") from None
    if array.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {array.shape}")
    if array.size == 0:
        raise ValueError(f"{name} is empty")
    if length is not None and array.size != length:
        raise ValueError(f"{name} has {array.size} values, expected {length}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains non-finite values (NaN or inf)")
    return array


def text_label(name: str, label: object) -> str:
    if not isinstance(label, str) or not label.strip():
        raise ValueError(f"{name} must be a non-empty string, got {label!r}")
    return label


def save_png(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` as PNG at ``path`` (parent folder created) and close it, even on error."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=DPI, format="png")
    finally:
        plt.close(fig)
    return path
