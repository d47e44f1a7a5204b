"""Per-element stress–strain histories of the cave DEM, accumulated one sample (frame) at a time.

Strain is measured over *strain intervals*: from an anchor sample until ``strain_interval_months`` of
draw have passed (0 = every sample), then the current sample becomes the anchor. Element-scale strain
between consecutive samples is dominated by non-affine rattling, which a sum of increments piles up
(on the default sector, Γ of the lowest elements after six months fell from 1.85 with every event
sampled to 0.52, 0.48 and 0.44 with intervals of 20, 50 and 100 events, ≈ 0.6–3 months); the
coherent shear of the flow adds up over an interval and is what the shear cell's Γ (plate travel /
gap) means. An element drawn before its interval closes gets the partial interval from the anchor to
its last sample. Over each strain interval, for every element in the anchor and the closing sample:

* F from the anchor to the current positions, only common elements as neighbours
  (:func:`cavefrag.cave.kinematics.deformation_gradients`); where F is invalid it is I (no strain);
* dΓ = √(tr C̄ − 3), C̄ = J^(−2/3) FᵀF: the amount of simple shear with the same isochoric invariant
  (:func:`cavefrag.cave.kinematics.shear_strain_increment`; exact for a simple shear of any amount);
  an inverted F (det ≤ 0) counts as invalid; gamma = Σ dΓ;
* stress_gamma_pa = Σ p̄ dΓ ≈ ∫ p dΓ, p̄ the mean over the interval's two samples of the *mean* stress
  p = tr σ/3 (Cauchy, compression positive, :mod:`cavefrag.cave.stress`): the σ of the shear energy
  E = ξσΓ (paper eq. 6) is taken to be the mean stress;
* zone from dΓ/Δmonth and |u|/Δmonth over the interval (:mod:`cavefrag.cave.zones`); Δmonth = 0 adds
  no time (zone −1). A sample's ``shear_strain_increment``, ``valid`` and ``zone`` are those of the
  interval that closes at it (``interval_start`` = the anchor's sample index, −1 where none closes).

* max_interval_mean_stress_pa: the largest time-mean of the (compressive) mean stress over one strain
  interval (trapezoid over its samples, tension as 0; a drawn element's partial last interval
  included; an element in one sample only: that sample's stress). Hardin's compression takes it: a
  mean over a month of draw converges as sampling gets denser, a maximum over samples does not.

Displacement and path length are summed over consecutive samples.

A new element gets entry_month = the month of the first sample it is in (it entered between samples); an
element missing from a sample (drawn) stops accumulating; last_month is the last sample it was in.

The HDF5 file is written as samples arrive, on ``.{name}.tmp`` next to ``path``, renamed on ``close``. Any
exception in ``add`` or ``close`` (a ValueError for bad input too) aborts the accumulator and removes the
temp file, as does one in the body of ``with HistoryAccumulator(...)``. Only one sample is kept in memory.
The file's fields, units and readers are in :mod:`cavefrag.cave.history_file`, the input frame
(:class:`~cavefrag.cave.history_sample.Sample`) and its checks in :mod:`cavefrag.cave.history_sample`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.cave import kinematics, stress
from cavefrag.cave.history_file import (
    ELEMENT_FIELDS,
    SAMPLE_UNITS,
    STRAIN_MEASURE,
    STRESS_MEASURE,
    WORK_FIELDS,
    write_dataset,
)
from cavefrag.cave.history_sample import Sample, checked_sample
from cavefrag.cave.zones import ZONES, ZoneThresholds, classify_zones
from cavefrag.core import checks
from cavefrag.liggghts.history import FORMAT_VERSION


class HistoryAccumulator:
    """Streams :class:`Sample` s into per-element histories and an HDF5 file (module docstring)."""

    def __init__(
        self,
        path: str | Path,
        box_lo_m: ArrayLike,
        box_hi_m: ArrayLike,
        periodic: Sequence[bool],
        solid_fraction: float,
        thresholds: ZoneThresholds,
        n_neighbours: int = 12,
        *,
        strain_interval_months: float = 0.0,
        attrs: Mapping[str, Any] | None = None,
        config_hash: str,
    ) -> None:
        self._lo, self._hi = kinematics.check_box(box_lo_m, box_hi_m)
        self._periodic = tuple(bool(p) for p in kinematics.check_periodic(periodic))
        checks.in_range("solid_fraction", solid_fraction, 0.0, 1.0, low_open=True)
        if not isinstance(n_neighbours, int | np.integer) or n_neighbours < 3:
            raise ValueError(f"n_neighbours must be an integer ≥ 3, got {n_neighbours!r}")
        self.path = Path(path)
        self.tmp_path = self.path.with_name(f".{self.path.name}.tmp")
        self._phi, self._k, self._thresholds = float(solid_fraction), int(n_neighbours), thresholds
        self._table = {k: np.zeros((0, *t), dtype=d) for k, (_, d, t, _) in ELEMENT_FIELDS.items()}
        self._row: dict[int, int] = {}  # element id → table row
        # since each element's last interval close: Σ p̄ Δmonth (Pa·month) and Σ Δmonth
        self._stress_months, self._months = np.zeros(0), np.zeros(0)
        self._n_samples = 0
        self._prev: dict[str, Any] | None = None
        self._anchor: dict[str, Any] | None = None
        self._interval_months = float(checks.non_negative("strain_interval_months", strain_interval_months))
        own = {"config_hash": config_hash, "format_version": FORMAT_VERSION, "solid_fraction": self._phi,
               "n_neighbours": self._k, "strain_measure": STRAIN_MEASURE, "stress_measure": STRESS_MEASURE,
               "zones": ",".join(ZONES), "box_lo_m": self._lo, "box_hi_m": self._hi, "n_samples": 0,
               "n_elements": 0, "periodic": np.array(self._periodic),
               "strain_interval_months": self._interval_months, **thresholds.as_attrs()}  # fmt: skip
        clash = sorted(set(own).intersection(attrs or {}))
        if clash:
            raise ValueError(f"attrs may not set the reserved file attributes {clash}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._h5: h5py.File | None = h5py.File(self.tmp_path, "w")
        with self._aborting() as h5:
            for key, value in {**own, **(attrs or {})}.items():
                h5.attrs[key] = value

    def __enter__(self) -> HistoryAccumulator:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if exc_type is not None:
            self.abort()
        elif self._h5 is not None:
            self.close()

    def abort(self) -> None:
        """Close and remove the temp file; the accumulator cannot be used afterwards."""
        if self._h5 is not None:
            self._h5.close()
            self._h5 = None
        self.tmp_path.unlink(missing_ok=True)

    @contextmanager
    def _aborting(self) -> Iterator[h5py.File]:
        """The open file; any exception inside the block aborts the accumulator."""
        if self._h5 is None:
            raise ValueError(f"history {self.path} is already closed or aborted")
        try:
            yield self._h5
        except BaseException:
            self.abort()
            raise

    def add(self, sample: Sample) -> None:
        """Validate ``sample``, accumulate the interval since the previous one and write its group."""
        with self._aborting() as h5:
            self._add(h5, sample)

    def _rows(self, ids: NDArray[np.int64], month: float, positions: NDArray) -> NDArray[np.intp]:
        """Table rows of ``ids``; rows for new IDs are appended with entry_month and first position."""
        rows = np.array([self._row.get(i, -1) for i in ids.tolist()], dtype=np.intp)
        new = np.flatnonzero(rows < 0)
        if new.size:
            rows[new] = len(self._row) + np.arange(new.size)
            self._row.update(zip(ids[new].tolist(), rows[new].tolist(), strict=True))
            for key, (_, dtype, trail, init) in ELEMENT_FIELDS.items():
                grown = np.full((new.size, *trail), init, dtype=dtype)
                self._table[key] = np.concatenate([self._table[key], grown])
            self._table["id"][rows[new]] = ids[new]
            self._stress_months = np.concatenate([self._stress_months, np.zeros(new.size)])
            self._months = np.concatenate([self._months, np.zeros(new.size)])
            self._table["entry_month"][rows[new]] = month
            self._table["first_position_m"][rows[new]] = positions[new]
        return rows

    def _add(self, h5: h5py.File, sample: Sample) -> None:
        label, month = f"sample {self._n_samples}", float(sample.month)
        if not np.isfinite(month):
            raise ValueError(f"{label}: month must be finite, got {sample.month!r}")
        if self._prev is not None and month < self._prev["month"]:
            raise ValueError(f"{label}: month {month!r} is before the previous month {self._prev['month']!r}")
        data = checked_sample(sample, f"{label} (month {month:g})")
        ids, x = data["ids"], data["positions_m"]
        sigma = stress.element_stress_pa(data["stress_volume_pa_m3"], data["radius_m"], self._phi)
        p, tau = stress.mean_stress_pa(sigma), stress.octahedral_shear_stress_pa(sigma)
        rows, t = self._rows(ids, month, x), self._table
        columns = {"id": ids, "x_m": x[:, 0], "y_m": x[:, 1], "z_m": x[:, 2], "mean_stress_pa": p,
                   "octahedral_shear_stress_pa": tau, **self._interval(month, ids, x, p, rows)}  # fmt: skip
        t["last_month"][rows], t["last_position_m"][rows] = month, x
        t["mass_kg"][rows], t["radius_m"][rows] = data["mass_kg"], data["radius_m"]
        t["n_samples"][rows] += 1
        t["max_mean_stress_pa"][rows] = np.maximum(t["max_mean_stress_pa"][rows], p)
        t["max_octahedral_shear_stress_pa"][rows] = np.maximum(t["max_octahedral_shear_stress_pa"][rows], tau)
        group = h5.create_group(f"samples/{self._n_samples:06d}")
        group.attrs["month"] = month
        for name, values in columns.items():
            write_dataset(group, name, values, SAMPLE_UNITS[name])
        self._prev = {"month": month, "ids": ids, "x": x, "p": p, "index": self._n_samples, "rows": rows}
        if self._anchor is None or columns["interval_start"][0] >= 0:
            self._anchor = self._prev
        self._n_samples += 1

    def _interval(self, month: float, ids: NDArray, x: NDArray, p: NDArray, rows: NDArray) -> dict:
        """Path since the previous sample; the strain interval closing here (or the partial intervals of
        elements that left); return the sample's strain columns."""
        n = ids.size
        out = {"shear_strain_increment": np.zeros(n), "volumetric_strain_increment": np.zeros(n),
               "valid": np.zeros(n, dtype=bool), "matched": np.zeros(n, dtype=bool),
               "zone": np.full(n, -1, dtype=np.int8),
               "interval_start": np.full(1, -1, dtype=np.int64)}  # fmt: skip
        if self._prev is None:
            return out
        prev, anchor, t = self._prev, self._anchor, self._table
        _, ip, ic = np.intersect1d(prev["ids"], ids, assume_unique=True, return_indices=True)
        u = kinematics.minimum_image(x[ic] - prev["x"][ip], self._hi - self._lo, self._periodic)
        out["matched"][ic] = True
        step_months = month - prev["month"]
        compression = np.maximum(0.5 * (prev["p"][ip] + p[ic]), 0.0)  # no tension in rock fill
        self._stress_months[rows[ic]] += compression * step_months
        self._months[rows[ic]] += step_months
        t["displacement_m"][rows[ic]] += u
        t["path_length_m"][rows[ic]] += np.linalg.norm(u, axis=1)
        assert anchor is not None
        if anchor is not prev:  # elements gone since the previous sample: their partial interval
            left = np.setdiff1d(prev["ids"], ids, assume_unique=True)
            if left.size:
                self._strain(anchor, prev, left)
                self._close_stress(prev["rows"][np.isin(prev["ids"], left)])
        if month - anchor["month"] >= self._interval_months:
            current = {"month": month, "ids": ids, "x": x, "p": p, "rows": rows}
            _, ic2, dg, vol, ok, codes = self._strain(anchor, current, None)
            out["shear_strain_increment"][ic2], out["volumetric_strain_increment"][ic2] = dg, vol
            out["valid"][ic2], out["zone"][ic2] = ok, codes
            out["interval_start"][0] = anchor["index"]
            self._close_stress(rows)
        return out

    def _close_stress(self, rows: NDArray[np.intp]) -> None:
        """End the stress interval of ``rows``: their time-mean stress since the last close (if any
        time passed) updates their maximum, and the sums restart."""
        timed = rows[self._months[rows] > 0.0]
        mean = self._stress_months[timed] / self._months[timed]
        held = self._table["max_interval_mean_stress_pa"][timed]
        self._table["max_interval_mean_stress_pa"][timed] = np.where(
            np.isnan(held), mean, np.maximum(held, mean)
        )
        self._stress_months[rows], self._months[rows] = 0.0, 0.0

    def _strain(self, start: dict, end: dict, only: NDArray | None) -> tuple:
        """Accumulate the strain interval ``start`` → ``end`` for the elements in both (or in ``only``)."""
        common, ia, ie = np.intersect1d(start["ids"], end["ids"], assume_unique=True, return_indices=True)
        x0, x1 = start["x"][ia], end["x"][ie]
        if ie.size > self._k:
            f, ok = kinematics.deformation_gradients(x0, x1, self._lo, self._hi, self._periodic, self._k)
        else:  # too few common elements for a neighbourhood: no strain, counted as invalid
            f, ok = np.broadcast_to(np.eye(3), (ie.size, 3, 3)), np.zeros(ie.size, dtype=bool)
        dg, vol = kinematics.shear_strain_increment(f), kinematics.volumetric_strain_increment(f)
        inverted = ~np.isfinite(dg)  # det F <= 0: no deformation of rock fill; counted as invalid
        dg, vol, ok = np.where(inverted, 0.0, dg), np.where(inverted, 0.0, vol), ok & ~inverted
        pick = np.ones(ie.size, dtype=bool) if only is None else np.isin(common, only)
        r = end["rows"][ie][pick]
        t = self._table
        t["gamma"][r] += dg[pick]
        compression = np.maximum(0.5 * (start["p"][ia] + end["p"][ie]), 0.0)  # no tension in rock fill
        t["stress_gamma_pa"][r] += compression[pick] * dg[pick]
        t["n_intervals"][r] += 1
        t["n_invalid_intervals"][r] += ~ok[pick]
        dm = end["month"] - start["month"]
        codes = np.full(ie.size, -1, dtype=np.int8)
        if dm > 0.0:
            dist = np.linalg.norm(
                kinematics.minimum_image(x1 - x0, self._hi - self._lo, self._periodic), axis=1
            )
            codes = classify_zones(dg / dm, dist / dm, self._thresholds)
            for code, zone in enumerate(ZONES):
                t[f"months_{zone}"][r[codes[pick] == code]] += dm
        return ia, ie, dg, vol, ok, codes

    def close(self, work: Mapping[str, ArrayLike] | None = None) -> dict[str, np.ndarray]:
        """Write ``elements/<name>`` (rows sorted by id), rename the file into place; return the table.

        ``work``: the frictional work (J) the DEM measured per element (:mod:`cavefrag.cave.energy`),
        columns ``id`` and :data:`WORK_FIELDS`; elements it does not name keep 0."""
        with self._aborting() as h5:
            if self._n_samples == 0:
                raise ValueError(f"history {self.path}: no samples were added")
            self._close_stress(np.arange(self._months.size))  # the open intervals at the end
            untimed = np.isnan(self._table["max_interval_mean_stress_pa"])  # one sample: its own stress
            self._table["max_interval_mean_stress_pa"][untimed] = np.maximum(
                self._table["max_mean_stress_pa"][untimed], 0.0
            )
            order = np.argsort(self._table["id"])
            table = {key: values[order] for key, values in self._table.items()}
            if work is not None:
                ids = np.asarray(work["id"], dtype=np.int64)
                rows = np.searchsorted(table["id"], ids)
                found = (rows < table["id"].size) & (
                    table["id"][np.minimum(rows, table["id"].size - 1)] == ids
                )
                for name in WORK_FIELDS:
                    table[name][rows[found]] = np.asarray(work[name], dtype=float)[found]
            for key, values in table.items():
                write_dataset(h5, f"elements/{key}", values, ELEMENT_FIELDS[key][0])
            h5.attrs["n_samples"], h5.attrs["n_elements"] = self._n_samples, table["id"].size
            h5.close()
            os.replace(self.tmp_path, self.path)
            self._h5 = None
        return table
