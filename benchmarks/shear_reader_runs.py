"""The shear runs that ``benchmarks/bench_shear_reader_memory.py`` reads: the CI cell at a particle count,
one compaction per count and one shear run per case (real LIGGGHTS runs), and the largest shear run of
``config/speed_accuracy_as_run.yaml`` whose size the benchmark extrapolates to.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SIGMA_N_PA = 24.8e3
SAMPLE_EVERY = 10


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
