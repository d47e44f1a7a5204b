"""Cost against the physical floor: each scene's whole rule chain (deck, LIGGGHTS with our sampling,
reading, histories) against a bare LIGGGHTS run of the same decks with no sampling output.

    .venv/bin/python benchmarks/bench_cost_floor.py [--config config/config.yaml] [--scene both]

The bare decks are our own decks with the `dump`/`dump_modify` lines removed (the compaction and the
settle have none; the draw keeps its per-event `write_dump` of the few drawn elements, which is the
draw's result, not sampling). Both run back to back in one process on the same machine, one rank,
after the whole chain. Writes benchmarks/results/cost_floor.csv.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

import pandas as pd

from cavefrag.cave.elements import build_histories
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.zones import ZoneThresholds
from cavefrag.config import load_config
from cavefrag.liggghts.history import write_history
from cavefrag.liggghts.runner import run_liggghts
from cavefrag.shear_cell.history import history_datasets
from cavefrag.shear_cell.runs import read_shear_run, run_compaction, run_shear
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params

HERE = Path(__file__).resolve().parent
SAMPLING_COMMANDS = ("dump", "dump_modify", "undump")


def bare_deck(deck: Path, out: Path) -> Path:
    """``deck`` without its sampling output (lines whose command is in SAMPLING_COMMANDS)."""
    lines = [
        line
        for line in deck.read_text().splitlines()
        if line.split()[:1] not in ([c] for c in SAMPLING_COMMANDS)
    ]
    out.write_text("\n".join(lines) + "\n")
    return out


def bare_run(deck: Path, source_dir: Path, bare_dir: Path, inputs: list[str], ranks: int = 1) -> float:
    """Wall time (s) of ``deck`` stripped of sampling, run in ``bare_dir`` with ``inputs`` copied in,
    on ``ranks`` MPI ranks (the same as the whole chain's)."""
    bare_dir.mkdir(parents=True, exist_ok=True)
    for name in inputs:
        target = bare_dir / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(source_dir / name, target)
    stripped = bare_deck(deck, bare_dir / deck.name)
    t0 = time.perf_counter()
    run_liggghts(
        stripped,
        bare_dir,
        bare_dir / (deck.stem + ".log"),
        ranks=ranks,
        output_dirs=("frames", "drawn", "post"),
    )
    return time.perf_counter() - t0


def shear_cell(cfg: dict, root: Path) -> dict:
    setup = ShearCellSetup.from_config(dem_params(cfg))
    sigma = float(cfg["shear_cell"]["study_xi"]["sigma_n_pa"])
    work = root / "shear"
    t0 = time.perf_counter()
    compact = run_compaction(setup, sigma, work, work / "compact.log")
    t1 = time.perf_counter()
    result = run_shear(setup, sigma, compact["gap_m"], work, work / "shear.log")
    t2 = time.perf_counter()
    history = read_shear_run(setup, work, compact["restart_step"])
    write_history(work / "history.h5", history_datasets(history), {"sigma_n_target_pa": sigma}, "bench")
    t3 = time.perf_counter()
    bare_compact = bare_run(work / "compact.in", work, root / "shear_bare_compact", [])
    bare_shear = bare_run(work / "shear.in", work, root / "shear_bare", ["compacted.restart"])
    return {
        "scene": "shear_cell",
        "ranks": 1,
        "atoms": setup.particles,
        "steps": result.steps,
        "sample_every_steps": setup.sample_every_steps,
        "whole_chain_s": t3 - t0,
        "liggghts_with_sampling_s": (t1 - t0) + result.wall_time_s,
        "python_post_processing_s": t3 - t2,
        "bare_liggghts_s": bare_compact + bare_shear,
    }


def cave(cfg: dict, root: Path, ranks: int) -> dict:
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    zones = cfg["cave"]["zones"]
    settle_dir, draw_dir = root / "settle", root / "settle" / "draw"
    t0 = time.perf_counter()
    state = run_settle(setup, settle_dir, settle_dir / "settle.log", ranks=ranks)
    draw = run_draw(setup, settle_dir, draw_dir, draw_dir / "draw.log", ranks=ranks)
    t2 = time.perf_counter()
    build_histories(
        setup,
        draw_dir,
        root / "histories.h5",
        ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"]),
        zones["strain_neighbours"],
        "bench",
        strain_interval_months=zones["strain_interval_months"],
    )
    t3 = time.perf_counter()
    meshes = [str(p.relative_to(settle_dir)) for p in (settle_dir / "meshes").glob("*")]
    bare_settle = bare_run(settle_dir / "settle.in", settle_dir, root / "cave_bare_settle", meshes, ranks)
    restart = [str(p.relative_to(draw_dir)) for p in draw_dir.glob("*.restart")]
    draw_meshes = [str(p.relative_to(draw_dir)) for p in (draw_dir / "meshes").glob("*")]
    bare_draw = bare_run(
        draw_dir / "draw.in", draw_dir, root / "cave_bare_draw", restart + draw_meshes, ranks
    )
    return {
        "scene": "cave",
        "ranks": ranks,
        "atoms": state["elements"],
        "steps": draw["draw_end_step"] - draw["draw_start_step"],
        "sample_every_steps": setup.event_steps * setup.sample_every_events,
        "whole_chain_s": t3 - t0,
        "liggghts_with_sampling_s": t2 - t0,
        "python_post_processing_s": t3 - t2,
        "bare_liggghts_s": bare_settle + bare_draw,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", nargs="+", default=["config/config.yaml"])
    parser.add_argument("--scene", choices=("both", "shear_cell", "cave"), default="both")
    parser.add_argument(
        "--ranks", type=int, default=1, help="MPI ranks of the cave runs (the shear cell uses 1)"
    )
    parser.add_argument("--out", type=Path, default=HERE / "results" / "cost_floor.csv")
    args = parser.parse_args()
    cfg = load_config(*args.config)
    rows = []
    with tempfile.TemporaryDirectory(prefix="cost_floor_") as tmp:
        if args.scene in ("both", "shear_cell"):
            rows.append(shear_cell(cfg, Path(tmp)))
            print(json.dumps(rows[-1]))
        if args.scene in ("both", "cave"):
            rows.append(cave(cfg, Path(tmp), args.ranks))
            print(json.dumps(rows[-1]))
    table = pd.DataFrame(rows)
    table["ratio_whole_to_bare"] = table["whole_chain_s"] / table["bare_liggghts_s"]
    table["python_share_of_dem"] = table["python_post_processing_s"] / table["liggghts_with_sampling_s"]
    table["config"] = " ".join(args.config)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out, index=False)
    print(table.to_string())


if __name__ == "__main__":
    main()
