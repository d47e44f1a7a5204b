"""The layout of the cave's ``histories.h5`` and its readers: the per-element fields (unit, dtype,
shape, initial value) and the per-sample columns with their units, the strain and stress measures in
words (file attributes), one dataset writer (unit attribute, gzip for large arrays) and the readers of
the element table and the samples (config hash checked). The accumulator that writes the file is
:class:`cavefrag.cave.histories.HistoryAccumulator`."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import h5py
import numpy as np

from cavefrag.cave import kinematics
from cavefrag.cave.zones import ZONES

WORK_FIELDS = ("slip_work_j", "damping_work_j", "rolling_work_j")
"""Frictional work per element measured in the DEM's contacts (J, :mod:`cavefrag.cave.energy`)."""

STRAIN_MEASURE = kinematics.SHEAR_STRAIN_MEASURE
STRESS_MEASURE = (
    "stress_gamma_pa: sum over intervals of the mean stress tr(sigma)/3 (negative values, i.e. tension "
    "from missing wall contacts or collisions, count as 0), averaged over the interval's two "
    "samples, times the strain increment; sigma = -s phi / (4/3 pi R^3), compression positive, s stress/atom"
)

_F, _I, _NAN = np.float64, np.int64, np.nan
#: name: (unit, dtype, trailing shape, initial value) of the per-element table.
ELEMENT_FIELDS: dict[str, tuple[str, type, tuple[int, ...], float]] = {
    "id": ("1", _I, (), 0), "entry_month": ("month", _F, (), _NAN), "last_month": ("month", _F, (), _NAN),
    "n_samples": ("1", _I, (), 0), "n_intervals": ("1", _I, (), 0), "n_invalid_intervals": ("1", _I, (), 0),
    "first_position_m": ("m", _F, (3,), _NAN), "last_position_m": ("m", _F, (3,), _NAN),
    "displacement_m": ("m", _F, (3,), 0.0), "path_length_m": ("m", _F, (), 0.0),
    "mass_kg": ("kg", _F, (), _NAN), "radius_m": ("m", _F, (), _NAN),
    "gamma": ("1", _F, (), 0.0), "stress_gamma_pa": ("Pa", _F, (), 0.0),
    "max_mean_stress_pa": ("Pa", _F, (), -np.inf), "max_octahedral_shear_stress_pa": ("Pa", _F, (), -np.inf),
    "max_interval_mean_stress_pa": ("Pa", _F, (), _NAN),
    **{name: ("J", _F, (), 0.0) for name in WORK_FIELDS},
    **{f"months_{zone}": ("month", _F, (), 0.0) for zone in ZONES},
}  # fmt: skip
SAMPLE_UNITS = {"id": "1", "x_m": "m", "y_m": "m", "z_m": "m", "mean_stress_pa": "Pa",
                "octahedral_shear_stress_pa": "Pa", "shear_strain_increment": "1",
                "volumetric_strain_increment": "1", "valid": "1", "matched": "1", "zone": "1",
                "interval_start": "1"}  # fmt: skip


def write_dataset(group: h5py.Group, name: str, values: np.ndarray, unit: str) -> None:
    """Write ``values`` as dataset ``name`` of ``group`` with its ``units`` attribute (gzip when large)."""
    big = values.size > 4096
    dset = group.create_dataset(name, data=values, compression="gzip" if big else None, shuffle=big)
    dset.attrs["units"] = unit


def _check_hash(h5: h5py.File, path: str | Path, expected_hash: str | None) -> None:
    found = h5.attrs.get("config_hash")
    found = found.decode() if isinstance(found, bytes) else found
    if expected_hash is not None and found != expected_hash:
        raise ValueError(f"{path} was made with config hash {found!r}, expected {expected_hash!r}")


def read_element_table(path: str | Path, expected_hash: str | None = None) -> dict[str, np.ndarray]:
    """The per-element table ``elements/<name>`` of a history file (config hash checked if given)."""
    with h5py.File(path, "r") as h5:
        _check_hash(h5, path, expected_hash)
        return {name: dset[()] for name, dset in h5["elements"].items()}


def read_draw_attributes(path: str | Path) -> tuple[float, int | None]:
    """DEM months the draw ran before the mine's month 0 (``cave.draw.warm_up_columns``; 0 if none) and
    the sector's drawpoint count (None in a file written before it was recorded)."""
    with h5py.File(path, "r") as h5:
        count = h5.attrs.get("n_drawpoints")
        return float(h5.attrs.get("warm_up_months", 0.0)), None if count is None else int(count)


def iter_samples(path: str | Path, expected_hash: str | None = None) -> Iterator[tuple[float, dict]]:
    """Yield ``(month, {dataset: array})`` per sample group in order, reading one group at a time."""
    with h5py.File(path, "r") as h5:
        _check_hash(h5, path, expected_hash)
        samples = h5["samples"]
        for name in sorted(samples):
            group = samples[name]
            yield float(group.attrs["month"]), {key: dset[()] for key, dset in group.items()}
