"""The cave sector DEM (settle + a shortened draw) on 1 and then 2 MPI ranks: wall time, atom-steps/s
and the speed-up, to decide how many ranks a cave job should ask for.

    .venv/bin/python benchmarks/bench_cave_ranks.py [--config config/config.yaml] [--months 1]
        [--ranks 1 2] [--launcher mpirun] [--out benchmarks/results/cave_ranks.csv]

Each rank count runs its own settle and then draws the settled sector for ``--months`` (the config's
report months are not used; the draw schedule, element size and contact model are the config's).
Per rank count and stage (settle, draw, both): elements, DEM steps, wall time, atom-steps/s
(LIGGGHTS's own loop time, summed over ranks), and against the first rank count the speed-up of the
wall time, the parallel efficiency and the speed-up of the atom-steps/s. The fill inserts per MPI
subdomain, so the rank counts may settle different numbers of elements: then compare the rates.
The 1-minute load average is recorded per run: on a shared machine a speed-up is only as good as the
idle cores it had. Writes benchmarks/results/cave_ranks.csv.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import tempfile
import time
from pathlib import Path

import pandas as pd

from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config
from cavefrag.liggghts.runner import LAUNCHERS, mpi_launcher

HERE = Path(__file__).resolve().parent


def positive_months(text: str) -> float:
    value = float(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"--months must be a positive number of months, got {text!r}")
    return value


def positive_ranks(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"--ranks must be positive integers, got {text!r}")
    return value


def run_both(setup: CaveSetup, root: Path, ranks: int) -> list[dict]:
    """Settle and draw ``setup`` on ``ranks`` ranks in ``root``; one row per stage."""
    root.mkdir(parents=True, exist_ok=True)
    load = os.getloadavg()[0]
    start = time.perf_counter()
    settle = run_settle(setup, root, root / "settle.log", ranks=ranks)
    settle_s = time.perf_counter() - start
    draw_dir = root / "draw"
    draw_dir.mkdir()
    start = time.perf_counter()
    draw = run_draw(setup, root, draw_dir, draw_dir / "draw.log", ranks=ranks)
    draw_s = time.perf_counter() - start
    elements = int(settle["elements"])
    settle_steps = int(settle["step"])
    draw_steps = int(draw["draw_end_step"] - draw["draw_start_step"])
    rows = [
        {
            "stage": "settle",
            "atoms": elements,
            "steps": settle_steps,
            "wall_s": settle_s,
            "liggghts_wall_s": settle["wall_time_s"],
            "atom_steps_per_s": settle["atom_steps_per_s"],
        },
        {
            "stage": "draw",
            "atoms": elements,
            "steps": draw_steps,
            "wall_s": draw_s,
            "liggghts_wall_s": draw["wall_time_s"],
            "atom_steps_per_s": draw["atom_steps_per_s"],
            "events": draw["events"],
            "drawn_kg": draw["drawn_kg_liggghts"],
            "remaining_atoms": draw["remaining_elements"],
        },
    ]
    rows.append(
        {
            "stage": "settle+draw",
            "atoms": elements,
            "steps": settle_steps + draw_steps,
            "wall_s": settle_s + draw_s,
            "liggghts_wall_s": settle["wall_time_s"] + draw["wall_time_s"],
        }
    )
    for row in rows:
        row.update(ranks=ranks, load_1min=load)
    return rows


def speedups(table: pd.DataFrame) -> pd.DataFrame:
    """Speed-up against the first rank count: of the wall time (``speedup``, and per rank
    ``efficiency``) and of the atom-steps/s (``rate_speedup``: fair when the rank counts settled
    different numbers of elements)."""
    first = table[table["ranks"] == table["ranks"].iloc[0]].set_index("stage")
    table["speedup"] = table["stage"].map(first["wall_s"]) / table["wall_s"]
    table["efficiency"] = table["speedup"] / (table["ranks"] / table["ranks"].iloc[0])
    table["rate_speedup"] = table["atom_steps_per_s"] / table["stage"].map(first["atom_steps_per_s"])
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=HERE.parent / "config" / "config.yaml")
    parser.add_argument("--months", type=positive_months, default=1.0, help="months of draw (default 1)")
    parser.add_argument("--ranks", type=positive_ranks, nargs="+", default=[1, 2])
    parser.add_argument("--launcher", choices=LAUNCHERS, default="mpirun")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "cave_ranks.csv")
    args = parser.parse_args()
    cfg = load_config(args.config)
    if cfg["cave"]["loading"] != "dem":
        parser.error(f"{args.config}: cave.loading is {cfg['cave']['loading']!r}; the benchmark needs 'dem'")
    setup = dataclasses.replace(
        CaveSetup.from_config(settle_params(cfg), draw_params(cfg)), draw_months=args.months
    )
    if max(args.ranks) > (os.cpu_count() or 1):
        print(f"warning: {max(args.ranks)} ranks on {os.cpu_count()} cores: oversubscribed", flush=True)
    rows: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="cave_ranks_") as tmp, mpi_launcher(args.launcher):
        for ranks in args.ranks:
            rows += run_both(setup, Path(tmp) / f"ranks_{ranks}", ranks)
            print(pd.DataFrame(rows[-3:]).to_string(index=False), flush=True)
    table = speedups(pd.DataFrame(rows))
    table.insert(0, "config", args.config.name)
    table.insert(1, "months", args.months)
    table["launcher"] = args.launcher
    table["host"] = platform.node()
    table["cores"] = os.cpu_count()
    first = ["config", "months", "ranks", "stage", "atoms", "steps", "wall_s", "atom_steps_per_s"]
    first += ["speedup", "rate_speedup"]
    table = table[first + [c for c in table.columns if c not in first]]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out, index=False, float_format="%.6g")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
