"""Comminution convergence (docs/design.md §10): the drawpoint PSD of every reporting window against the sieve
ratio of the size classes and against the energy bins of the hybrid products.

Both knobs are run on the same drawn elements (loadings, masses, windows), one knob at a time around
the config: ``size_ratio`` with one product per element (the workflow's method), ``energy_bins`` on
the config's size grid. Errors are those of :func:`cavefrag.studies.speed_accuracy.psd_errors`
against the knob's reference (its finest value), each the largest over the windows.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from cavefrag.comminution import psd
from cavefrag.comminution.checks import check_size_class_count
from cavefrag.hybrid.products import CaveMaterial, ElementLoading
from cavefrag.hybrid.windows import window_products
from cavefrag.studies.speed_accuracy import PSD_ERRORS, worst_window_errors

STUDY = "comminution"
KNOBS = ("size_ratio", "energy_bins")
DEFAULT_KNOB_VALUES: dict[str, tuple[float, ...]] = {
    "size_ratio": (2.0, psd.SQRT2, 2.0**0.25),
    "energy_bins": (8, 16, 32, 64, 128, 256),
}
"""Values run per knob (besides the config's own): sieve ratio (–) and bins (0 = one product per element)."""
EXACT_BINS = 0
"""``energy_bins`` value of one product per element: the workflow's method and the exact reference."""
COLUMNS = (
    "study",
    "knob",
    "value",
    "is_default",
    "is_reference",
    "wall_time_s",
    *PSD_ERRORS,
)
ERRORS = PSD_ERRORS


def comminution_study(
    loading: ElementLoading,
    masses_kg: ArrayLike,
    groups: ArrayLike,
    n_groups: int,
    size_classes: Mapping[str, Any],
    primary_psd: Mapping[str, Any],
    material: CaveMaterial,
    knob_values: Mapping[str, Sequence[float]] | None = None,
    clock: Callable[[], float] = time.perf_counter,
) -> pd.DataFrame:
    """One row per setting (columns :data:`COLUMNS`): each knob value's wall time and drawpoint-PSD
    errors against the knob's reference, the largest over the groups (reporting windows) that drew.

    ``loading``, ``masses_kg``, ``groups`` and ``n_groups`` are as :func:`window_products` takes them;
    ``size_classes`` (``top_m``, ``bottom_m``, ``ratio``) and ``primary_psd`` are the validated config
    sections. ``knob_values`` maps each knob to the values run (default :data:`DEFAULT_KNOB_VALUES`;
    a knob left out is not run); the config's own value is always added: its ``ratio``, and
    :data:`EXACT_BINS`. The reference is the smallest ratio, and one product per element for the bins.
    ``p50_error``/``p80_error`` are relative, ``passing_error_pp`` the largest difference of cumulative
    passing over the reference grid's sieves (a coarser grid is interpolated in log size onto them),
    ``fines_error_pp`` the difference at 1 mm (percentage points).
    """
    values = dict(DEFAULT_KNOB_VALUES if knob_values is None else knob_values)
    unknown = sorted(set(values) - set(KNOBS))
    if unknown:
        raise ValueError(f"unknown comminution knob(s) {unknown}; choose from {', '.join(KNOBS)}")
    masses = np.asarray(masses_kg, dtype=float)
    drew = np.bincount(np.asarray(groups, dtype=np.int64), weights=masses, minlength=n_groups) > 0.0
    if not drew.any():
        raise ValueError("no group (reporting window) drew any mass: nothing to compare")
    default_grid = _grid(size_classes, float(size_classes["ratio"]))
    rows: list[dict[str, Any]] = []
    for knob in (k for k in KNOBS if k in values):
        if knob == "size_ratio":
            settings = _settings(values[knob], float(size_classes["ratio"]), finest=min, check=_check_ratio)
        else:
            settings = _settings(values[knob], EXACT_BINS, finest=lambda _: EXACT_BINS, check=_check_bins)
        runs = []
        for value, is_default, is_reference in settings:
            grid = _grid(size_classes, value) if knob == "size_ratio" else default_grid
            primary = psd.primary_from_config(primary_psd, grid)
            bins = None if knob == "size_ratio" or value == EXACT_BINS else int(value)
            start = clock()
            result = window_products(
                grid, primary, loading, material, masses, groups, n_groups, energy_bins=bins
            )
            wall = clock() - start
            runs.append((grid, result["drawpoint"][drew]))
            rows.append(
                {
                    "study": STUDY,
                    "knob": knob,
                    "value": float(value),
                    "is_default": is_default,
                    "is_reference": is_reference,
                    "wall_time_s": float(wall),
                }
            )
        reference_grid, reference = runs[[s[2] for s in settings].index(True)]
        for row, (grid, drawpoint) in zip(rows[-len(runs) :], runs, strict=True):
            if row["is_reference"]:  # itself: psd_errors' log interpolation at its own sieves rounds (~1e-13)
                row.update(dict.fromkeys(ERRORS, 0.0))
            else:
                row.update(worst_window_errors(grid, drawpoint, reference_grid, reference))
    return pd.DataFrame(rows, columns=list(COLUMNS))


def _settings(
    values: Sequence[float],
    default: float,
    finest: Callable[[list[float]], float],
    check: Callable[[float], None],
) -> list[tuple[float, bool, bool]]:
    """(value, is_default, is_reference) for the knob's values and its default, ascending, each once."""
    merged: list[float] = []
    for value in sorted([float(v) for v in values] + [float(default)]):
        check(value)
        if not merged or not np.isclose(value, merged[-1], rtol=1e-12, atol=0.0):
            merged.append(value)
    reference = finest(merged)
    return [
        (
            v,
            bool(np.isclose(v, default, rtol=1e-12, atol=0.0)),
            bool(np.isclose(v, reference, rtol=1e-12, atol=0.0)),
        )
        for v in merged
    ]


def _check_ratio(value: float) -> None:
    if not np.isfinite(value) or value <= 1.0:
        raise ValueError(f"size_ratio = {value!r} must be a number > 1")


def _check_bins(value: float) -> None:
    if not float(value).is_integer() or value < 0:
        raise ValueError(f"energy_bins = {value!r} must be a whole number ≥ 0 (0 = one product per element)")


def _grid(size_classes: Mapping[str, Any], ratio: float) -> psd.SizeGrid:
    spec = {**size_classes, "ratio": ratio}
    check_size_class_count(spec)
    return psd.grid_from_config(spec)
