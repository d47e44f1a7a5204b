"""One reading of a shear run for ``benchmarks/bench_shear_reader_memory.py``, measured in the fresh process
that makes it: the list reader the streaming one replaced, and the resident memory of this process.

The benchmark runs :func:`measure` in a subprocess of its own script (``--measure READER WORKDIR``), so
that the process imports what the benchmark imports and then only reads.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import resource
import time
from pathlib import Path

import numpy as np

MB = 1e6


def old_read_shear_run(setup, workdir: Path, start_step: int):
    """``read_shear_run`` before streaming, as far as memory goes: both dumps read whole into lists of
    frames, a dict of all atom frames sorted by id, then reduced by the package's ``shear_history``.

    The list reader's reduction was the same arithmetic (its frozen copy, the independent reference
    the streaming reader is checked against bit for bit, is in tests/shear_cell/test_streaming_reader.py);
    here only what it held matters: every frame of both dumps, and a sorted copy of every atom frame."""
    from cavefrag.liggghts.ave_time import read_ave_time
    from cavefrag.liggghts.dumps import DumpFrame, read_binary_dump, read_text_dump
    from cavefrag.shear_cell.history import shear_history
    from cavefrag.shear_cell.setup import ATOM_COLUMNS, CONTACT_COLUMNS, CONTACT_DUMP_COLUMNS, SHEAR_FILES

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
    contacts_by_step = {f.step: f for f in contact_frames}
    return shear_history(
        atoms_by_step.values(), contacts_by_step.values(), stress_rows, energy_rows, setup, start_step
    )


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
