"""From a finished draw to element histories and the loading of every drawn element (docs/design.md §7, §9).

The stress of an element is its ``stress/atom`` over its share of the bulk volume V_i/φ, with φ the
solid fraction *measured* in the settled column (the DEM packs looser than the mine's bulk porosity
says; using the configured φ would overstate stresses by their ratio). Frames are read one at a time
(``frames/frame_<step>.bin``) into the streaming :class:`~cavefrag.cave.histories.HistoryAccumulator`;
each frame's month is the sector clock before that step's extraction
(:meth:`DrawLog.sector_month_before`). The loading of a drawn element is its own path: the air-gap fall
at the month it entered the sector (eq. 5), ∫σ dΓ and Γ for the shear energy (eq. 6), its maximum
octahedral (mean) stress for Hardin, and the void ratio of the bulk.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.cave.draw_log import DrawLog, read_draw_log
from cavefrag.cave.histories import HistoryAccumulator
from cavefrag.cave.history_file import WORK_FIELDS, iter_samples
from cavefrag.cave.history_sample import Sample
from cavefrag.cave.setup import FRAME_COLUMNS, CaveSetup, air_gap_at
from cavefrag.cave.work_table import WORK_TABLE, read_work_table
from cavefrag.cave.zones import SHEARING, ZoneThresholds
from cavefrag.core.progress import Progress
from cavefrag.liggghts.dumps import DumpFrame, dump_files, read_dump_file

STRESS_COLUMNS = tuple(f"c_sa[{k}]" for k in range(1, 7))


def read_frame(path: Path) -> DumpFrame:
    """The one frame of a sampled-frame file."""
    frames = read_dump_file(path, FRAME_COLUMNS)
    if len(frames) != 1:
        raise ValueError(f"{path}: expected one frame, found {len(frames)}")
    return frames[0]


def frame_sample(path: Path, log: DrawLog, frame: DumpFrame | None = None) -> tuple[int, Sample]:
    """The one frame of ``path`` (or ``frame``, already read from it) as a :class:`Sample`, and its step."""
    frame = read_frame(path) if frame is None else frame
    month = float(log.sector_month_before(np.array([frame.step]))[0])
    return frame.step, Sample(
        month=month,
        ids=frame.column("id").astype(np.int64),
        positions_m=frame.columns_of("x", "y", "z"),
        radius_m=frame.column("radius"),
        mass_kg=frame.column("mass"),
        stress_volume_pa_m3=frame.columns_of(*STRESS_COLUMNS),
    )


def measured_solid_fraction(sample: Sample, setup: CaveSetup) -> float:
    """Solid fraction of the settled column: element volume in a slab from 4 radii above the apex
    pillars to 4 radii below the top, over the slab's volume (sphere centres in the slab)."""
    g, margin = setup.geometry, 4.0 * setup.radius_large_m
    low, high = g.drawbell_depth_m + margin, g.top_m - margin
    if high - low < 2.0 * margin:
        raise ValueError(f"the column ({g.column_height_m} m) is too short to measure its solid fraction")
    z = sample.positions_m[:, 2]
    inside = (z >= low) & (z < high)
    volume = 4.0 / 3.0 * np.pi * np.sum(sample.radius_m[inside] ** 3)
    return float(volume / (g.footprint_m2 * (high - low)))


def build_histories(
    setup: CaveSetup,
    workdir: str | Path,
    histories_path: str | Path,
    thresholds: ZoneThresholds,
    n_neighbours: int,
    config_hash: str,
    strain_interval_months: float = 0.0,
) -> tuple[DrawLog, dict[str, NDArray], list[int]]:
    """Stream every frame of a draw in ``workdir`` into ``histories_path``; returns the draw log, the
    element table and the frame steps."""
    workdir = Path(workdir)
    log = read_draw_log(workdir / "drawn", setup.schedule)
    paths = dump_files(workdir / "frames" / "frame_*.bin")
    if len(paths) < 2:
        raise ValueError(f"{workdir}/frames: {len(paths)} frames; the draw needs at least two samples")
    box = None
    steps = []
    periodic = (setup.boundary == "periodic",) * 2 + (False,)
    accumulator = None
    progress = Progress("cave histories", len(paths), "frames", len(paths) / 10.0)
    try:
        for done, path in enumerate(paths, start=1):
            frame = read_frame(path)
            step, sample = frame_sample(path, log, frame)
            if accumulator is None:
                box = frame.box_m
                solid_fraction = measured_solid_fraction(sample, setup)
                attrs = {
                    "timestep_s": setup.timestep_s,
                    "element_radius_m": setup.element_radius_m,
                    "configured_solid_fraction": setup.solid_fraction,
                    "solid_fraction_source": "measured in the settled column (cave.elements)",
                    "warm_up_months": setup.warm_up_months,
                    "n_drawpoints": setup.geometry.n_drawpoints,
                }
                accumulator = HistoryAccumulator(
                    histories_path,
                    box[:, 0],
                    box[:, 1],
                    periodic,
                    solid_fraction,
                    thresholds,
                    n_neighbours,
                    strain_interval_months=strain_interval_months,
                    attrs=attrs,
                    config_hash=config_hash,
                )
            accumulator.add(sample)
            progress.update(done)
            steps.append(step)
        assert accumulator is not None
        table = accumulator.close(read_work_table(workdir / WORK_TABLE))
    except BaseException:
        if accumulator is not None:
            accumulator.abort()
        raise
    return log, table, steps


def drawn_loading(
    log: DrawLog,
    table: Mapping[str, NDArray],
    air_gap_m: float,
    air_gap_table: Mapping[str, Any] | None,
    warm_up_months: float = 0.0,
) -> pd.DataFrame:
    """One row per drawn element: draw log + its path (entry month, fall height, Γ, ∫σdΓ, max σ_oct).

    ``month`` and ``entry_month`` are the mine's months: DEM months − ``warm_up_months`` (negative
    for what was drawn or entered during the warm-up). ``complete_history`` is True for elements that
    entered at the top of the column after the draw began (DEM entry month > 0), so that the DEM saw
    their whole way down; the settled fill's elements start part-way with no history.

    Raises ValueError when a drawn element was never sampled (its path is unknown).
    """
    ids = np.asarray(table["id"])
    index = pd.Index(ids)
    rows = index.get_indexer(log.table["id"].to_numpy())
    if np.any(rows < 0):
        missing = log.table["id"].to_numpy()[rows < 0][:10].tolist()
        raise ValueError(f"drawn elements never sampled (sample more often): {missing}")
    out = log.table.copy()
    out["month"] = out["month"].to_numpy(float) - warm_up_months
    entry = np.asarray(table["entry_month"], dtype=float)[rows]
    out["complete_history"] = entry > 0.0
    out["entry_month"] = entry - warm_up_months
    out["fall_height_m"] = air_gap_at(out["entry_month"].to_numpy(), air_gap_m, air_gap_table)
    out["gamma"] = np.asarray(table["gamma"])[rows]
    out["stress_gamma_pa"] = np.asarray(table["stress_gamma_pa"])[rows]
    for name in WORK_FIELDS:
        out[name] = np.asarray(table[name])[rows]
    out["max_mean_stress_pa"] = np.maximum(np.asarray(table["max_mean_stress_pa"])[rows], 0.0)
    out["max_interval_mean_stress_pa"] = np.asarray(table["max_interval_mean_stress_pa"])[rows]
    for name in ("months_plug", "months_shearing", "months_stagnant"):
        out[name] = np.asarray(table[name])[rows]
    return out


def inertial_numbers(
    histories_path: str | Path, steps: list[int], setup: CaveSetup, thresholds: ZoneThresholds
) -> dict[str, float]:
    """Inertial number I = γ̇ d / sqrt(p / ρ_s) of the shearing elements over the sample intervals.

    γ̇ = ΔΓ / Δt_DEM over each strain interval (the DEM's accelerated time), d the mean element
    diameter, p the mean stress;
    quasi-static flow needs I ≲ 10⁻². Returns the median, 90th percentile and maximum.
    """
    values = []
    diameter = 2.0 * setup.element_radius_m
    for k, (_, sample) in enumerate(iter_samples(histories_path)):
        start = int(sample["interval_start"][0])
        if start < 0:
            continue  # no strain interval closes at this sample
        dt = (steps[k] - steps[start]) * setup.timestep_s
        shearing = sample["zone"] == SHEARING
        rate = sample["shear_strain_increment"][shearing] / dt
        p = np.maximum(sample["mean_stress_pa"][shearing], 1.0)
        values.append(rate * diameter / np.sqrt(p / setup.density_kg_m3))
    found = np.concatenate(values) if values else np.zeros(0)
    if found.size == 0:
        return {"median": float("nan"), "p90": float("nan"), "max": float("nan"), "n": 0}
    return {
        "median": float(np.median(found)),
        "p90": float(np.percentile(found, 90)),
        "max": float(found.max()),
        "n": int(found.size),
    }
