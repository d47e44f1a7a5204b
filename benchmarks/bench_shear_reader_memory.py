"""Peak memory of reading a shear run (``read_shear_run``): the streaming reader against the old list reader.

    nice -n 10 .venv/bin/python benchmarks/bench_shear_reader_memory.py [--quick] [--keep DIR]
    nice -n 10 .venv/bin/python benchmarks/bench_shear_reader_memory.py --largest

Real LIGGGHTS dumps of the CI shear cell (``config/ci.yaml``; 300 particles, and 1200 and 3000 with
the plan area scaled as the speed_accuracy study scales it), sampled every 10 steps so that a short
run gives many samples; the strain target sets the run length (500 to 4000 samples; ``CASES``). Each
reading runs in a fresh subprocess that only imports and reads; it reports its resident memory after
the imports (the baseline) and its peak resident memory while reading (VmHWM, reset after the
imports; ``ru_maxrss`` as well). "list" is the old path (frozen copy below, checks left out: every
frame of both dumps in lists, then dicts of all frames), "stream" is ``read_shear_run`` (one atom and
one contact frame at a time, docs/design.md §12). The two histories are checked to be identical (SHA-256 of
every array). The streaming peak above the baseline is fitted as the history arrays (slip_work_j:
8 B per particle-sample) plus a fixed, a per-particle (per-frame) and a per-sample term, and
extrapolated to the largest shear run of ``config/speed_accuracy_as_run.yaml``. Writes
benchmarks/results/shear_reader_memory.csv and .md. ``--quick`` skips the largest case (1200
particles x 4000 samples, whose list read needs 4.4 GB). About 2 minutes on 2 cores. ``--largest``
makes one run as large as the largest study run (about 4 GB of dumps) and measures the streaming
reader on it (benchmarks/results/shear_reader_memory_largest.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SIGMA_N_PA = 24.8e3
SAMPLE_EVERY = 10
CASES = [(300, 500), (300, 2000), (1200, 1000), (3000, 500), (1200, 4000)]  # (particles, samples)
MB = 1e6


# ------------------------------------------------------------------ the old list reader (frozen copy)


def old_read_shear_run(setup, workdir: Path, start_step: int):
    """``read_shear_run`` before streaming: both dumps read whole into lists of frames, then dicts."""
    from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
    from cavefrag.liggghts.ave_time import read_ave_time
    from cavefrag.liggghts.dumps import DumpFrame, read_binary_dump, read_text_dump
    from cavefrag.shear_cell.history import ShearHistory
    from cavefrag.shear_cell.setup import (
        ATOM_COLUMNS,
        CONTACT_COLUMNS,
        CONTACT_DUMP_COLUMNS,
        SAMPLE_TYPE,
        SHEAR_FILES,
    )
    from cavefrag.shear_cell.slipwork import slip_sample

    atom_frames = read_binary_dump(workdir / SHEAR_FILES["atoms_dump"], ATOM_COLUMNS)
    contact_frames = []
    for frame in read_text_dump(workdir / SHEAR_FILES["contacts_dump"]):
        if frame.columns != CONTACT_DUMP_COLUMNS:
            raise ValueError(f"contact dump at step {frame.step}: columns {frame.columns}")
        contact_frames.append(DumpFrame(frame.step, frame.box_m, CONTACT_COLUMNS, frame.data, frame.tilt))
    stress_rows = read_ave_time(workdir / SHEAR_FILES["stress_file"])
    energy_rows = read_ave_time(workdir / SHEAR_FILES["energy_file"])

    def sorted_by_id(frame):
        order = np.argsort(frame.column("id"), kind="stable")
        return DumpFrame(frame.step, frame.box_m, frame.columns, frame.data[order])

    atoms_by_step = {f.step: sorted_by_id(f) for f in atom_frames}
    stress_by_step = {int(r[0]): r for r in stress_rows}
    energy_by_step = {int(r[0]): r for r in energy_rows}
    steps = sorted(
        f.step
        for f in contact_frames
        if f.step > start_step and f.step in atoms_by_step and f.step in stress_by_step
    )
    contacts_by_step = {f.step: f for f in contact_frames}
    first = atoms_by_step[steps[0]]
    sample_rows = first.column("type").astype(int) == SAMPLE_TYPE
    particle_id = first.column("id").astype(np.int64)[sample_rows]
    step_arr = np.asarray(steps, dtype=np.int64)
    interval_s = np.diff(np.concatenate([[start_step], step_arr])) * setup.timestep_s
    area = setup.length_x_m * setup.length_y_m
    n_s, n_p = len(steps), particle_id.size
    slip_work = np.zeros((n_s, n_p))
    slip_total, damping, elastic, kinetic = (np.zeros(n_s) for _ in range(4))
    for k, step in enumerate(steps):
        atoms = atoms_by_step[step]
        sample = slip_sample(atoms, contacts_by_step[step], setup)
        per_atom = np.zeros(atoms.n_rows)
        half = 0.5 * sample.power_w * interval_s[k]
        np.add.at(per_atom, sample.i, half)
        np.add.at(per_atom, sample.j, half)
        slip_work[k] = per_atom[sample_rows]
        slip_total[k] = sample.power_w.sum() * interval_s[k]
        damping[k] = sample.damping_power_w.sum() * interval_s[k]
        elastic[k] = sample.elastic_energy_j.sum()
        kinetic[k] = energy_by_step[step][1:3].sum() if step in energy_by_step else np.nan
    stress = np.array([stress_by_step[s] for s in steps])
    travel = setup.plate_speed_m_s * setup.timestep_s * (step_arr - start_step)
    strain_increment = np.diff(np.concatenate([[0.0], travel])) / stress[:, 3]
    z_first = first.column("z")[sample_rows]
    z_last = atoms_by_step[steps[-1]].column("z")[sample_rows]
    masses = first.column("mass")[sample_rows]
    return ShearHistory(
        step=step_arr,
        time_s=(step_arr - start_step) * setup.timestep_s,
        strain=np.cumsum(strain_increment),
        sigma_n_pa=stress[:, 1],
        tau_pa=stress[:, 2],
        gap_m=stress[:, 3],
        particle_id=particle_id,
        radius_m=first.column("radius")[sample_rows],
        mass_kg=masses,
        slip_work_j=slip_work,
        slip_total_j=slip_total,
        damping_j=damping,
        elastic_j=elastic,
        kinetic_j=kinetic,
        plate_work_j=-stress[:, 2] * area * setup.plate_speed_m_s * interval_s,
        plate_normal_work_j=-stress[:, 1] * area * stress[:, 4] * interval_s,
        gravity_work_j=float(np.sum(masses * STANDARD_GRAVITY_M_S2 * (z_first - z_last))),
    )


# ------------------------------------------------------------------------- the measuring subprocess


def _max_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / MB  # Linux: KiB


def _status_mb(key: str) -> float:
    """``VmRSS`` (resident now) or ``VmHWM`` (peak resident) of this process, from /proc (MB)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(f"{key}:"):
            return int(line.split()[1]) * 1024 / MB
    raise RuntimeError(f"no {key} in /proc/self/status")


def _reset_peak() -> bool:
    """Reset this process's peak RSS (VmHWM) to its current RSS (Linux >= 4.0); False if refused."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def measure(reader: str, workdir: Path) -> dict:
    """In this (fresh) process: import, note the resident memory, read the run, note its peak.

    The imports' own transient peak would hide a small reading peak in ``ru_maxrss``, so the peak
    (VmHWM) is reset after the imports where the kernel allows it."""
    import gc

    from cavefrag.shear_cell.runs import read_shear_run
    from cavefrag.shear_cell.setup import ShearCellSetup

    setup = ShearCellSetup(**json.loads((workdir / "setup.json").read_text()))
    start_step = json.loads((workdir / "compact.json").read_text())["restart_step"]
    gc.collect()
    import_peak = _max_rss_mb()
    reset = _reset_peak()
    baseline = _status_mb("VmRSS")
    t0 = time.perf_counter()
    read = old_read_shear_run if reader == "list" else read_shear_run
    history = read(setup, workdir, start_step)
    seconds = time.perf_counter() - t0
    peak, ru_maxrss = _status_mb("VmHWM") if reset else _max_rss_mb(), _max_rss_mb()  # before hashing
    digest = hashlib.sha256()
    for field in dataclasses.fields(history):
        digest.update(np.ascontiguousarray(getattr(history, field.name)).tobytes())
    return {
        "import_peak_mb": import_peak,
        "baseline_mb": baseline,
        "peak_mb": peak,
        "ru_maxrss_mb": ru_maxrss,
        "peak_reset": reset,
        "read_s": seconds,
        "samples": int(history.step.size),
        "particles": int(history.particle_id.size),
        "history_mb": history.slip_work_j.nbytes / MB,
        "sha256": digest.hexdigest(),
    }


def run_measurement(reader: str, workdir: Path) -> dict:
    """``measure`` in a subprocess that only imports and reads (its own ru_maxrss)."""
    out = subprocess.run(
        [sys.executable, __file__, "--measure", reader, str(workdir)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


# ------------------------------------------------------------------------------------ the shear runs


def cell_setup(particles: int):
    """The CI cell with ``particles`` (plan area scaled with them, as the speed_accuracy study does)."""
    from cavefrag.config import load_config
    from cavefrag.shear_cell.setup import ShearCellSetup, dem_params
    from cavefrag.studies.settings import apply_setting

    cfg = load_config(REPO / "config" / "ci.yaml")
    cfg = apply_setting(cfg, "shear_cell", "particles", particles)
    setup = ShearCellSetup.from_config(dem_params(cfg))
    return dataclasses.replace(setup, sample_every_steps=SAMPLE_EVERY)


def make_runs(root: Path, cases: list[tuple[int, int]]) -> list[Path]:
    """One compaction per particle count, then one shear run per case (its own directory); runs
    already in ``root`` (``--keep``) are reused."""
    from cavefrag.shear_cell.runs import run_compaction, run_shear

    runs, compacted = [], {}
    for particles, samples in cases:
        workdir = root / f"shear_{particles}p_{samples}s"
        runs.append(workdir)
        if (workdir / "compact.json").exists():
            continue
        setup = cell_setup(particles)
        if particles not in compacted:
            cdir = root / f"compact_{particles}"
            cdir.mkdir(parents=True, exist_ok=True)
            t0 = time.perf_counter()
            compacted[particles] = (cdir, run_compaction(setup, SIGMA_N_PA, cdir, cdir / "compact.log"))
            print(f"compaction of {particles} particles: {time.perf_counter() - t0:.0f} s", flush=True)
        cdir, compact = compacted[particles]
        strain = samples * SAMPLE_EVERY * setup.plate_speed_m_s * setup.timestep_s / compact["gap_m"]
        setup = dataclasses.replace(setup, strain_target=strain)
        workdir.mkdir(parents=True, exist_ok=True)
        shutil.copy2(cdir / "compacted.restart", workdir / "compacted.restart")
        t0 = time.perf_counter()
        run_shear(setup, SIGMA_N_PA, compact["gap_m"], workdir, workdir / "shear.log")
        print(f"shear run {workdir.name}: {time.perf_counter() - t0:.0f} s", flush=True)
        (workdir / "setup.json").write_text(json.dumps(dataclasses.asdict(setup)))
        (workdir / "compact.json").write_text(json.dumps(compact))
    return runs


def largest_study_run() -> dict:
    """The shear setting of config/speed_accuracy_as_run.yaml with the most particles x samples."""
    from cavefrag.config import load_config
    from cavefrag.shear_cell.runs import COMPACTED_GAP_OVER_FILL, expected_read_memory_mb
    from cavefrag.shear_cell.setup import ShearCellSetup, dem_params
    from cavefrag.studies.settings import study_settings

    cfg = load_config(REPO / "config" / "speed_accuracy_as_run.yaml")
    rows = []
    for setting in study_settings(cfg, "shear_cell"):
        setup = ShearCellSetup.from_config(dem_params(setting.config))
        gap = COMPACTED_GAP_OVER_FILL * setup.fill_height_m()
        samples = setup.shear_steps(gap) / setup.sample_every_steps
        rows.append(
            {
                "setting": setting.label,
                "particles": setup.particles,
                "samples": samples,
                "expected_read_memory_mb": expected_read_memory_mb(setup),
            }
        )
    return max(rows, key=lambda r: (r["particles"] * r["samples"], r["particles"]))


# ------------------------------------------------------------------------------------------- report


def fit_streaming(table: pd.DataFrame) -> tuple[float, float, float]:
    """The streaming peak above the baseline less the history arrays, fitted as ``c0 + a P + b S``:
    (c0 in MB, a in B per particle, b in B per sample), least squares over the streaming rows."""
    stream = table[table.reader == "stream"]
    above = (stream.above_baseline_mb - stream.history_mb).to_numpy()
    design = np.column_stack([np.ones(len(stream)), stream.particles / MB, stream.samples / MB])
    (c0, a, b), *_ = np.linalg.lstsq(design, above, rcond=None)
    return float(c0), float(a), float(b)


def write_report(table: pd.DataFrame, largest: dict, out: Path) -> None:
    c0, per_particle, per_sample = fit_streaming(table)
    baseline = float(table.baseline_mb.max())
    n_p, n_s = largest["particles"], largest["samples"]
    history_mb = 8.0 * n_p * n_s / MB
    frame_mb = c0 + (per_particle * n_p + per_sample * n_s) / MB
    extrapolated = baseline + frame_mb + history_mb
    old = table[table.reader == "list"]
    old_per_ps = float(((old.above_baseline_mb * MB) / (old.particles * old.samples)).max())
    old_extrapolated = baseline + old_per_ps * n_p * n_s / MB
    table.to_csv(out.with_suffix(".csv"), index=False)
    shown = table[
        [
            *("reader", "particles", "samples", "atoms_dump_mb", "contacts_dump_mb", "baseline_mb"),
            *("peak_mb", "above_baseline_mb", "history_mb", "read_s"),
        ]
    ]
    lines = [
        "# Shear-run reader: peak memory, list reader vs streaming (benchmarks/bench_shear_reader_memory.py)",
        "",
        f"Machine: {platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}, "
        f"pandas {pd.__version__}. CI shear cell (config/ci.yaml; more particles: plan area scaled), sampled "
        f"every {SAMPLE_EVERY} steps. Each reading runs in a fresh subprocess that only imports and reads: "
        "baseline = its resident memory after the imports, peak = its peak resident memory while reading "
        "(VmHWM, reset after the imports; `ru_maxrss` alone would include the imports' transient peak and, "
        "after fork + exec, the parent's). Both readers give the same history, bit for bit (SHA-256 of "
        "every array). read_s is wall time on a shared 2-core machine (indicative only).",
        "",
        "```",
        shown.to_string(index=False, float_format=lambda v: f"{v:.4g}"),
        "```",
        "",
        "Streaming: peak above the baseline = the history arrays (slip_work_j, 8 B per particle-sample) "
        f"+ {c0:.1f} MB + {per_particle:.0f} B per particle (one atom and one contact frame being read "
        f"and reduced) + {per_sample:.0f} B per sample (the stress and energy logs, the per-sample "
        "arrays): a least-squares fit over the streaming rows. List reader: up to "
        f"{old_per_ps:.0f} B per particle-sample.",
        "",
        f"Largest shear run of config/speed_accuracy_as_run.yaml: `{largest['setting']}`, "
        f"{n_p} particles x {n_s:.0f} samples ({n_p * n_s / 1e6:.2f} M particle-samples; "
        "`timestep_fraction~0.05`, `sample_every_steps~25` and `strain_target~50` at 1500 particles have "
        "as many).",
        "",
        f"* streaming: {baseline:.0f} MB baseline + {frame_mb:.1f} MB (fixed, per-frame and per-sample "
        f"terms) + {history_mb:.0f} MB history = **{extrapolated:.0f} MB** (limit 1000 MB); "
        f"`expected_read_memory_mb` (above the baseline, with margins) gives "
        f"{largest['expected_read_memory_mb']:.0f} MB",
        f"* list reader (old): ~{old_extrapolated:.0f} MB",
    ]
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def measure_largest(keep: Path | None) -> None:
    """A run of as many particles x samples as the largest study run, read by the streaming reader:
    its peak measured beside the extrapolation of ``write_report``."""
    largest = largest_study_run()
    case = (int(largest["particles"]), round(largest["samples"]))
    root = keep or Path(tempfile.mkdtemp(prefix="shear_reader_memory_"))
    try:
        (workdir,) = make_runs(root, [case])
        result = run_measurement("stream", workdir)
        dumps = ("atoms.bin", "contacts.local")
        dumps_mb = sum((workdir / "post" / name).stat().st_size for name in dumps) / MB
    finally:
        if keep is None:
            shutil.rmtree(root, ignore_errors=True)
    lines = [
        "# Streaming shear-run reader at the largest study run's size (--largest)",
        "",
        f"Machine: {platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}. "
        f"`{largest['setting']}` of config/speed_accuracy_as_run.yaml has {case[0]} particles x {case[1]} "
        f"samples; a CI cell of {result['particles']} particles sampled every {SAMPLE_EVERY} steps for "
        f"{result['samples']} samples has as many ({dumps_mb:.0f} MB of dumps).",
        "",
        f"* peak resident memory while reading: **{result['peak_mb']:.0f} MB** (baseline after the imports "
        f"{result['baseline_mb']:.0f} MB, history arrays {result['history_mb']:.0f} MB; limit 1000 MB)",
        f"* read time {result['read_s']:.0f} s on a shared 2-core machine (indicative only)",
    ]
    (HERE / "results" / "shear_reader_memory_largest.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--measure", nargs=2, metavar=("READER", "WORKDIR"), help=argparse.SUPPRESS)
    parser.add_argument("--quick", action="store_true", help="skip the largest case")
    parser.add_argument("--keep", type=Path, help="keep (and reuse) the runs in this directory")
    parser.add_argument(
        "--largest", action="store_true",
        help="only the largest study run's size, streaming reader only (shear_reader_memory_largest.md)",
    )  # fmt: skip
    args = parser.parse_args()
    if args.measure:
        print(json.dumps(measure(args.measure[0], Path(args.measure[1]))))
        return
    if args.largest:
        measure_largest(args.keep)
        return
    cases = CASES[:-1] if args.quick else CASES
    root = args.keep or Path(tempfile.mkdtemp(prefix="shear_reader_memory_"))
    try:
        runs = make_runs(root, cases)
        rows = []
        for workdir in runs:
            results = {reader: run_measurement(reader, workdir) for reader in ("list", "stream")}
            if results["list"]["sha256"] != results["stream"]["sha256"]:
                raise RuntimeError(f"{workdir.name}: the two readers' histories differ")
            for reader, result in results.items():
                rows.append(
                    {
                        "reader": reader,
                        "particles": result["particles"],
                        "samples": result["samples"],
                        "atoms_dump_mb": (workdir / "post" / "atoms.bin").stat().st_size / MB,
                        "contacts_dump_mb": (workdir / "post" / "contacts.local").stat().st_size / MB,
                        "import_peak_mb": result["import_peak_mb"],
                        "baseline_mb": result["baseline_mb"],
                        "peak_mb": result["peak_mb"],
                        "ru_maxrss_mb": result["ru_maxrss_mb"],
                        "above_baseline_mb": result["peak_mb"] - result["baseline_mb"],
                        "history_mb": result["history_mb"],
                        "read_s": result["read_s"],
                    }
                )
                print(rows[-1], flush=True)
        write_report(pd.DataFrame(rows), largest_study_run(), HERE / "results" / "shear_reader_memory")
    finally:
        if args.keep is None:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
