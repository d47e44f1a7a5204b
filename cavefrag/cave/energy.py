"""Energy budget of the cave draw and the frictional work of every element, measured in the DEM.

The draw deck dumps every ``energy_every_steps`` steps the atoms (binary: position, v, ω, f, torque)
and every pair and mesh-wall contact (``compute pair/gran/local`` / ``wall/gran/local``, text at
``%.17g``: the sliding test needs the digits). :class:`EnergyMeter` reads the frames in order, each
once, deleted after (~3.4 MB a frame on the default sector): while a one-rank draw runs, or once a
draw on several ranks has run (:meth:`EnergyMeter.consume_ready`, :meth:`EnergyMeter.finish`). It rebuilds the
dissipation rates of every contact
(:mod:`cavefrag.liggghts.dissipation`: Coulomb slip, viscous damping, rolling friction) and
integrates them in time (trapezoid between frames), per element: a pair contact's work is shared
half and half by its two elements, a wall contact's goes to its element.

The budget is kept per extraction event (segment between two deletions). With
E = kinetic (translation + rotation) + gravitational potential + elastic (½K_n δ² + ½K_t |h|² of
every contact), a segment dissipates E(start) − E(end): gravity release − ΔKE − Δelastic. At an event
the drawn elements leave with their energy (and that of their contacts), and a top-up layer of caved
rock brings its potential energy (at rest, and the elastic energy of any overlap with the column).
``closure`` = measured (slip + damping + rolling) / budget dissipation; the CI sector closes within
1 % (:mod:`cavefrag.liggghts.dissipation`).

One frame's rates and energies, and a top-up layer's energy: :mod:`cavefrag.cave.energy_frame`; the
per-element work table the draw writes: :mod:`cavefrag.cave.work_table`.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.cave.energy_dumps import (
    ATOM_COLUMNS,
    ENERGY_FILES,
    PAIR_COLUMNS,
    WALL_COLUMNS,
    energy_columns,
)
from cavefrag.cave.energy_frame import CHANNELS, EnergyFrame, energy_frame, read_layers, top_up_energy
from cavefrag.cave.overlaps import OverlapMaximum
from cavefrag.cave.setup import CaveSetup
from cavefrag.core.progress import Progress
from cavefrag.liggghts.dissipation import LinearContact
from cavefrag.liggghts.dump_binary import read_binary_dump
from cavefrag.liggghts.dump_frame import DumpFrame
from cavefrag.liggghts.dump_text import read_text_dump

BUDGET_TERMS = (
    "gravity_work_j", "kinetic_energy_change_j", "elastic_energy_change_j", "dissipated_j",
    "drawn_out_kinetic_j", "drawn_out_elastic_j", "top_up_potential_j", "top_up_overlap_elastic_j",
    *(f"{c}_j" for c in CHANNELS), "pair_j", "wall_j",
)  # fmt: skip
"""The terms of the draw's energy budget (J), summed over its events (module docstring)."""
_STEP = re.compile(r"_(\d+)\.(bin|txt)$")


@dataclass
class EnergyMeter:
    """Streams the energy frames of one draw (module docstring)."""

    workdir: Path
    law: LinearContact
    periodic_lengths_m: tuple[float | None, float | None, float | None]
    event_steps: int
    every_steps: int
    layer_files: Sequence[Path]
    start_step: int | None = None
    frames: int = 0
    _work: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    _prev: EnergyFrame | None = None
    _segment_start: dict[str, float] | None = None
    _pending_insert: EnergyFrame | None = None
    _totals: dict[str, float] = field(default_factory=dict)
    _layers: pd.DataFrame | None = None
    overlaps: OverlapMaximum = field(default_factory=OverlapMaximum)
    _busy_s: float = 0.0

    def __post_init__(self) -> None:
        if self.every_steps < 1 or self.event_steps % self.every_steps:
            raise ValueError(
                f"energy_every_steps = {self.every_steps} must be ≥ 1 and divide "
                f"event_steps = {self.event_steps}"
            )
        self._work = {c: np.zeros(0) for c in CHANNELS}
        self._totals = dict.fromkeys(BUDGET_TERMS, 0.0)
        self._layers = read_layers(self.layer_files)

    # -- reading ---------------------------------------------------------------------------------
    def _path(self, kind: str, step: int) -> Path:
        return self.workdir / ENERGY_FILES[f"energy_{kind}_dump"].replace("*", str(step))

    def pending_steps(self) -> list[int]:
        """Steps of the atom frames on disk, in order."""
        steps = []
        for path in (self.workdir / "energy").glob("atoms_*.bin"):
            match = _STEP.search(path.name)
            if match:
                steps.append(int(match.group(1)))
        return sorted(steps)

    def _load(self, step: int) -> tuple[DumpFrame, NDArray, NDArray]:
        """The atom frame and the pair and wall contact arrays dumped at ``step``."""
        (atoms,) = read_binary_dump(self._path("atoms", step), ATOM_COLUMNS)
        (pairs,) = read_text_dump(self._path("pairs", step))
        (walls,) = read_text_dump(self._path("walls", step))
        return (atoms, pairs.columns_of(*energy_columns("pgl", PAIR_COLUMNS)),
                walls.columns_of(*energy_columns("wgl", WALL_COLUMNS)))  # fmt: skip

    def _frame(
        self, step: int, dumped: tuple[DumpFrame, NDArray, NDArray], drop: NDArray | None
    ) -> EnergyFrame:
        """The frame of ``step`` from its dumped arrays, without the elements in ``drop``."""
        return energy_frame(step, *dumped, drop, self.law, self.periodic_lengths_m, self.overlaps)

    # -- accumulation ----------------------------------------------------------------------------
    def _add_work(self, frame: EnergyFrame, weight_s: float) -> None:
        top = int(frame.ids.max(initial=0)) + 1
        for channel in CHANNELS:
            work = self._work[channel]
            if work.size < top:
                self._work[channel] = work = np.concatenate([work, np.zeros(top - work.size)])
            work[frame.ids] += weight_s * frame.power[channel]  # ids are unique within a frame
            self._totals[f"{channel}_j"] += weight_s * float(frame.power[channel].sum())
        self._totals["pair_j"] += weight_s * frame.contact_power["pair"]
        self._totals["wall_j"] += weight_s * frame.contact_power["wall"]

    def _drawn_at(self, step: int) -> NDArray[np.int64]:
        files = list((self.workdir / "drawn").glob(f"dp*_{step}.txt"))
        if not files:
            return np.zeros(0, dtype=np.int64)
        ids = [pd.read_csv(p, sep=r"\s+", skiprows=9, header=None, usecols=[0]).iloc[:, 0] for p in files]
        return np.concatenate([np.asarray(x, dtype=np.int64) for x in ids])

    def consume(self, step: int) -> None:
        """Read the frame of ``step`` (frames must come in order), add its interval, delete its files."""
        if self.start_step is None:
            self.start_step = step
        dumped = self._load(step)
        frame = self._frame(step, dumped, None)
        if self._pending_insert is not None:  # the previous frame ended an event: what came in since
            assert self._layers is not None
            potential, overlap = top_up_energy(
                self._layers, self._pending_insert, frame.ids, self.periodic_lengths_m, self.law.kn_n_per_m
            )
            assert self._segment_start is not None
            self._segment_start["potential"] += potential
            self._segment_start["elastic"] += overlap
            self._totals["top_up_potential_j"] += potential
            self._totals["top_up_overlap_elastic_j"] += overlap
            self._pending_insert = None
        if self._prev is not None:
            half = 0.5 * (step - self._prev.step) * self.law.timestep_s
            self._add_work(self._prev, half)
            self._add_work(frame, half)
        else:
            self._segment_start = dict(frame.energy)
        self.frames += 1
        self._prev = frame
        if step > self.start_step and (step - self.start_step) % self.event_steps == 0:
            self._end_segment(frame, dumped)
        for kind in ("atoms", "pairs", "walls"):
            self._path(kind, step).unlink()

    def _end_segment(self, frame: EnergyFrame, dumped: tuple[DumpFrame, NDArray, NDArray]) -> None:
        start = self._segment_start
        assert start is not None
        t = self._totals
        t["gravity_work_j"] += start["potential"] - frame.energy["potential"]
        t["kinetic_energy_change_j"] += frame.energy["kinetic"] - start["kinetic"]
        t["elastic_energy_change_j"] += frame.energy["elastic"] - start["elastic"]
        t["dissipated_j"] += sum(start.values()) - sum(frame.energy.values())
        drawn = self._drawn_at(frame.step)
        after = self._frame(frame.step, dumped, drawn) if drawn.size else frame
        t["drawn_out_kinetic_j"] += frame.energy["kinetic"] - after.energy["kinetic"]
        t["drawn_out_elastic_j"] += frame.energy["elastic"] - after.energy["elastic"]
        self._segment_start = dict(after.energy)
        self._prev = after
        self._pending_insert = after

    def consume_ready(self) -> None:
        """While the draw runs (one rank: the other cores are not LIGGGHTS's): read every frame on
        disk but the newest. A later frame is written in a later ``run``, after LIGGGHTS has dumped the
        elements an event drew, so every frame but the newest is complete with its drawn file."""
        started = time.perf_counter()
        for step in self.pending_steps()[:-1]:
            self.consume(step)
        self._busy_s += time.perf_counter() - started

    def finish(self) -> dict[str, float | int]:
        """Read every frame still on disk in order (after a draw on several ranks, all of them:
        reading them while LIGGGHTS runs takes CPU from its MPI ranks, which then wait for each
        other); the budget (J) and its closure."""
        steps = self.pending_steps()
        started = time.perf_counter()
        progress = Progress("cave energy frames", max(len(steps), 1), "frames", max(len(steps), 1) / 10.0)
        for done, step in enumerate(steps, start=1):
            self.consume(step)
            progress.update(done)
        t = dict(self._totals)
        measured = sum(t[f"{c}_j"] for c in CHANNELS)
        t["measured_dissipation_j"] = measured
        t["closure"] = measured / t["dissipated_j"] if t["dissipated_j"] > 0 else math.nan
        t["frames"] = self.frames
        t.update(self.overlaps.summary())
        t["energy_every_steps"] = self.every_steps
        t["processing_s"] = self._busy_s + time.perf_counter() - started
        return t

    def work_table(self) -> pd.DataFrame:
        """Frictional work of every element that was in a frame (J), by id."""
        ids = np.flatnonzero(np.any([self._work[c] != 0.0 for c in CHANNELS], axis=0))
        return pd.DataFrame({"id": ids.astype(np.int64),
                             **{f"{c}_work_j": self._work[c][ids] for c in CHANNELS}})  # fmt: skip


def meter_for(setup: CaveSetup, workdir: Path) -> EnergyMeter:
    """The meter of ``setup``'s draw in ``workdir`` (its top-up layer files already written)."""
    g = setup.geometry
    periodic = setup.boundary == "periodic"
    law = LinearContact(
        kn_n_per_m=setup.kn_n_per_m,
        kt_n_per_m=setup.kt_n_per_m,
        gamman_per_s=setup.gamman_per_s,
        gammat_per_s=setup.gamman_per_s,
        friction=setup.friction,
        rolling_friction=setup.rolling_friction,
        timestep_s=setup.timestep_s,
    )
    return EnergyMeter(
        workdir=workdir,
        law=law,
        periodic_lengths_m=(g.length_x_m if periodic else None, g.length_y_m if periodic else None, None),
        event_steps=setup.event_steps,
        every_steps=setup.energy_every_steps,
        layer_files=sorted((workdir / "top_up").glob("draw_*.data")),
    )
