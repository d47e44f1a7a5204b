"""The default sector's DEM (settle + 12 months of draw) at two draw speeds: cost and how much the
window drawpoint PSDs move when the draw is twice as slow (quasi-static check).

    .venv/bin/python benchmarks/bench_cave_draw.py [--config config/config.yaml] [--ranks 2]

One settle serves both draws (the restart). Per draw: wall time, atom-steps/s, events, timestep
fraction of the critical times, inertial number of the shearing elements, and per window the P50 and
P80 of the sector drawpoint PSD at the config's ξ. Writes benchmarks/results/cave_draw.csv and
benchmarks/results/cave_draw.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import tempfile
import time
from pathlib import Path

import pandas as pd

from cavefrag.cave.draw_log import write_draw_log
from cavefrag.cave.elements import build_histories, inertial_numbers
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.zones import ZoneThresholds
from cavefrag.comminution import psd
from cavefrag.config import load_config
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial

HERE = Path(__file__).resolve().parent


def draw_once(setup: CaveSetup, settle_dir: Path, workdir: Path, cfg: dict, ranks: int) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    summary = run_draw(setup, settle_dir, workdir, workdir / "draw.log", ranks=ranks)
    zones = cfg["cave"]["zones"]
    thresholds = ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"])
    start = time.perf_counter()
    log, _, steps = build_histories(
        setup,
        workdir,
        workdir / "histories.h5",
        thresholds,
        zones["strain_neighbours"],
        "bench",
        strain_interval_months=zones["strain_interval_months"],
    )
    histories_s = time.perf_counter() - start
    write_draw_log(workdir / "draw_log.csv", log)
    grid = psd.grid_from_config(cfg["size_classes"])
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    sector = DrawnSector.from_files(
        workdir / "histories.h5", workdir / "draw_log.csv", grid, primary, cfg["mine"], cfg["cave"]
    )
    start = time.perf_counter()
    prediction = sector.predict(CaveMaterial.from_config(cfg))
    hybrid_s = time.perf_counter() - start
    row = {
        "event_steps": setup.event_steps,
        "events": summary["events"],
        "draw_wall_s": summary["wall_time_s"],
        "atom_steps_per_s": summary["atom_steps_per_s"],
        "histories_s": histories_s,
        "hybrid_s": hybrid_s,
        "elements_drawn": len(log.table),
        "inertial_median": inertial_numbers(workdir / "histories.h5", steps, setup, thresholds)["median"],
    }
    for k, window in enumerate(sector.windows):
        retained = prediction.sector["drawpoint"][k]
        row[f"p50_m_{window.label}"] = psd.size_at_passing(grid, retained, 0.5)
        row[f"p80_m_{window.label}"] = psd.size_at_passing(grid, retained, 0.8)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=HERE.parent / "config" / "config.yaml")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--out", type=Path, default=HERE / "results" / "cave_draw.csv")
    args = parser.parse_args()
    cfg = load_config(args.config)
    base = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    rows = []
    with tempfile.TemporaryDirectory(prefix="cave_bench_") as tmp:
        root = Path(tmp)
        start = time.perf_counter()
        settle = run_settle(base, root, root / "settle.log", ranks=args.ranks)
        settle_s = time.perf_counter() - start
        for factor in (1, 2):
            setup = dataclasses.replace(base, event_steps=base.event_steps * factor)
            rows.append(draw_once(setup, root, root / f"draw_x{factor}", cfg, args.ranks))
            print(json.dumps(rows[-1]), flush=True)
    table = pd.DataFrame(rows)
    table.insert(0, "settle_wall_s", settle_s)
    table.insert(1, "elements_settled", settle["elements"])
    table["host"] = platform.node()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out, index=False, float_format="%.6g")
    p50 = [c for c in table.columns if c.startswith("p50_m_")]
    change = {c: abs(table[c].iloc[1] / table[c].iloc[0] - 1.0) for c in p50}
    fractions = {k: base.timestep_s / v for k, v in base.time_limits_s().items()}
    lines = [
        "# Cave sector draw: cost and draw-speed sensitivity (benchmarks/bench_cave_draw.py)",
        "",
        f"Config {args.config.name}: {base.geometry.drawpoints_x} x {base.geometry.drawpoints_y} drawpoints, "
        f"{base.geometry.column_height_m:g} m column, {settle['elements']} elements settled, "
        f"dt = {base.timestep_s:.4g} s ({', '.join(f'{v:.3f} of the {k}' for k, v in fractions.items())}), "
        f"{args.ranks} MPI ranks.",
        "",
        f"Settle: {settle_s:.0f} s wall.",
        "",
        "```",
        table.drop(columns=["host"]).T.to_string(float_format=lambda v: f"{v:.4g}"),
        "```",
        "",
        "Halving the draw speed (twice the DEM steps per extraction event) changes the window P50s by "
        + ", ".join(f"{100 * v:.1f} % ({k.removeprefix('p50_m_')})" for k, v in change.items())
        + ".",
    ]
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
