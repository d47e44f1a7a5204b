"""The report of ``benchmarks/bench_shear_reader_memory.py``: the streaming reader's peak fitted as fixed,
per-particle and per-sample terms, extrapolated to the largest study run, beside the list reader's.
"""

from __future__ import annotations

import platform
from pathlib import Path

import numpy as np
import pandas as pd
from shear_reader_measure import MB
from shear_reader_runs import SAMPLE_EVERY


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
