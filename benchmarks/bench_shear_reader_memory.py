"""Peak memory of reading a shear run (``read_shear_run``): the streaming reader against the old list reader.

    nice -n 10 .venv/bin/python benchmarks/bench_shear_reader_memory.py [--quick] [--keep DIR]
    nice -n 10 .venv/bin/python benchmarks/bench_shear_reader_memory.py --largest

Real LIGGGHTS dumps of the CI shear cell (``config/ci.yaml``; 300 particles, and 1200 and 3000 with
the plan area scaled as the speed_accuracy study scales it), sampled every 10 steps so that a short
run gives many samples; the strain target sets the run length (500 to 4000 samples; ``CASES``). Each
reading runs in a fresh subprocess that only imports and reads; it reports its resident memory after
the imports (the baseline) and its peak resident memory while reading (VmHWM, reset after the
imports; ``ru_maxrss`` as well). "list" holds what the old path held (every frame of both dumps in
lists, then dicts of all frames) before the package's ``shear_history`` reduces them, "stream" is
``read_shear_run`` (one atom and one contact frame at a time, docs/design.md §12). The two histories
are checked to be identical (SHA-256 of every array). The streaming peak above the baseline is
fitted as the history arrays (slip_work_j: 8 B per particle-sample) plus a fixed, a per-particle
(per-frame) and a per-sample term, and extrapolated to the largest shear run of
``config/speed_accuracy_as_run.yaml``. Writes benchmarks/results/shear_reader_memory.csv and .md.
``--quick`` skips the largest case (1200 particles x 4000 samples, whose list read needs 4.4 GB).
About 2 minutes on 2 cores. ``--largest`` makes one run as large as the largest study run (about 4 GB
of dumps) and measures the streaming reader on it (benchmarks/results/shear_reader_memory_largest.md).
The runs are made by ``shear_reader_runs.py``, each reading is measured by ``shear_reader_measure.py``
and the report written by ``shear_reader_report.py`` (siblings of this script).
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from shear_reader_measure import MB, measure
from shear_reader_report import write_report
from shear_reader_runs import SAMPLE_EVERY, largest_study_run, make_runs

HERE = Path(__file__).resolve().parent
CASES = [(300, 500), (300, 2000), (1200, 1000), (3000, 500), (1200, 4000)]  # (particles, samples)


def run_measurement(reader: str, workdir: Path) -> dict:
    """``measure`` in a subprocess that only imports and reads (its own ru_maxrss)."""
    out = subprocess.run(
        [sys.executable, __file__, "--measure", reader, str(workdir)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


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
