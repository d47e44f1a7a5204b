"""One DEM frame as the element histories take it (:class:`Sample`) and its checks: unique integer IDs,
the shapes of its arrays, finite values, positive radii and masses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Sample:
    """One DEM frame, already read: draw month (mass drawn / draw rate), unique element IDs ``(n,)``,
    positions ``(n, 3)`` (m), radii and masses ``(n,)`` and raw LIGGGHTS stress/atom ``(n, 6)`` (Pa·m³)."""

    month: float
    ids: NDArray[np.int64]
    positions_m: NDArray[np.float64]
    radius_m: NDArray[np.float64]
    mass_kg: NDArray[np.float64]
    stress_volume_pa_m3: NDArray[np.float64]


def checked_sample(sample: Sample, label: str) -> dict[str, NDArray]:
    """The arrays of ``sample`` (``ids`` as int64, the others as float) after its checks; a ValueError
    starting with ``label`` names the first problem."""
    ids = np.asarray(sample.ids)
    if ids.ndim != 1 or ids.dtype.kind not in "iu":
        raise ValueError(f"{label}: ids must be a 1-D integer array, got {ids.dtype} of shape {ids.shape}")
    unique, counts = np.unique(ids, return_counts=True)
    if np.any(counts > 1):
        raise ValueError(f"{label}: duplicate ids {unique[counts > 1][:10].tolist()}")
    n = ids.shape[0]
    out: dict[str, NDArray] = {"ids": ids.astype(np.int64)}
    shapes = {"positions_m": (n, 3), "radius_m": (n,), "mass_kg": (n,), "stress_volume_pa_m3": (n, 6)}
    for name, shape in shapes.items():
        values = np.asarray(getattr(sample, name), dtype=float)
        if values.shape != shape:
            raise ValueError(f"{label}: {name} must have shape {shape}, got {values.shape}")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{label}: {name} has non-finite values")
        out[name] = values
        if name in ("radius_m", "mass_kg") and np.any(values <= 0.0):
            raise ValueError(f"{label}: {name} must be > 0, got min {float(values.min())!r}")
    return out
