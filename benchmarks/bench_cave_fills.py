"""Is the window-to-window trend real? The default mine over several DEM fills and a slower draw.

    .venv/bin/python benchmarks/bench_cave_fills.py run [--slow-draw]   # Snakemake runs, ~10 min each
    .venv/bin/python benchmarks/bench_cave_fills.py report

Fills: the default mine (``config/config.yaml``) and the same mine with other fill seeds
(``benchmarks/configs/default_seed2.yaml``, ``default_seed3.yaml``): each is a new settle, warm-up and
draw, one realisation of the same cave. Draw speed: ``benchmarks/configs/default_event1600.yaml``
(``cave.draw.event_steps`` 1600 against the default 800, the fill of the default seed) when it has
been run (``run --slow-draw``); otherwise the draw-speed error of the speed-accuracy study
(:data:`cavefrag.hybrid.precision.DRAW_SPEED_ERROR`, per window, √2 × that for a difference).

``report`` reads each run's window PSDs (``results/<mine>/psd``) and gives, per figure (drawpoint P50,
P80, % < 1 mm; SAG-feed P80, % < 1 mm), each window's mean over the fills with the standard deviation
between fills, the window-to-window trend with its error (standard error over the fills and the
draw-speed difference in quadrature) and whether it exceeds twice that error; and, beside the
scatter between fills, the batch-means error each run reports for itself (``summary.json`` →
``errors``). Writes benchmarks/results/cave_fills.md and .csv.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.config import load_config
from cavefrag.core.stages import SAG_FEED_STAGE
from cavefrag.hybrid.precision import DRAW_SPEED_ERROR, RELATIVE_FIGURES
from cavefrag.hybrid.windows import reporting_windows

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results"
FILLS = (
    "config/config.yaml",
    "benchmarks/configs/default_seed2.yaml",
    "benchmarks/configs/default_seed3.yaml",
)
SLOW_DRAW = "benchmarks/configs/default_event1600.yaml"
FIGURES = (
    ("drawpoint", "p50_m", "drawpoint P50 (m)"),
    ("drawpoint", "p80_m", "drawpoint P80 (m)"),
    ("drawpoint", "percent_below_1mm", "drawpoint < 1 mm (%)"),
    (SAG_FEED_STAGE, "p80_m", "SAG-feed P80 (m)"),
    (SAG_FEED_STAGE, "percent_below_1mm", "SAG-feed < 1 mm (%)"),
)


def windows_of(cfg: dict) -> list[str]:
    return [w.label for w in reporting_windows(cfg["mine"]["report_months"])]


def figures_of(config: str) -> tuple[dict, dict]:
    """({(window, stage, figure): value} from the run's PSD CSVs, the run's own summary errors)."""
    cfg = load_config(REPO / config)
    results = REPO / "results" / cfg["mine"]["name"]
    out = {}
    for window in windows_of(cfg):
        for stage in ("drawpoint", SAG_FEED_STAGE):
            grid, retained = read_psd_csv(results / "psd" / f"{stage}_{window}.csv")
            for name, value in psd.summary_statistics(grid, retained).items():
                out[window, stage, name] = value
    summary = pd.read_json(results / "summary.json", typ="series")
    return out, summary["errors"]


def run(slow_draw: bool) -> None:
    for config in (*FILLS, SLOW_DRAW) if slow_draw else FILLS:
        cfg = load_config(REPO / config)
        target = f"results/{cfg['mine']['name']}/summary.json"
        print(f"snakemake {target} --configfile {config}", flush=True)
        subprocess.run(
            [sys.executable, "-m", "snakemake", "--cores", "2", target, "--configfile", config],
            cwd=REPO,
            check=True,
        )


def report() -> None:
    fills = [figures_of(c) for c in FILLS]
    slow_summary = REPO / "results" / load_config(REPO / SLOW_DRAW)["mine"]["name"] / "summary.json"
    slow = figures_of(SLOW_DRAW)[0] if slow_summary.exists() else None
    windows = sorted({w for w, _, _ in fills[0][0]})
    first, last = windows[0], windows[-1]
    rows = []
    for stage, name, label in FIGURES:
        values = np.array([[f[0][w, stage, name] for w in windows] for f in fills])  # (fills, windows)
        own = np.array([[f[1][w][stage][name]["realisation_error"] for w in windows] for f in fills])
        trend = values[:, -1] - values[:, 0]
        trend_se = trend.std(ddof=1) / math.sqrt(len(fills))
        if slow is not None:
            speed = abs((slow[last, stage, name] - slow[first, stage, name]) - trend[0])
        else:  # the speed-accuracy study's per-window error, for a difference of two windows
            scale = abs(values[0, 0]) if name in RELATIVE_FIGURES else 1.0
            speed = math.sqrt(2.0) * DRAW_SPEED_ERROR[name] * scale
        error = math.hypot(trend_se, speed)
        rows.append(
            {
                "figure": label,
                **{f"mean {w}": values[:, k].mean() for k, w in enumerate(windows)},
                **{f"sd between fills {w}": values[:, k].std(ddof=1) for k, w in enumerate(windows)},
                **{
                    f"batch-means error {w} (mean of the runs)": own[:, k].mean()
                    for k, w in enumerate(windows)
                },
                "trend (last - first window), mean": trend.mean(),
                "trend standard error over fills": trend_se,
                "trend draw-speed difference": speed,
                "trend error": error,
                "trend exceeds 2 x error": bool(abs(trend.mean()) > 2.0 * error),
            }
        )
    table = pd.DataFrame(rows)
    RESULTS.mkdir(parents=True, exist_ok=True)
    table.to_csv(RESULTS / "cave_fills.csv", index=False)
    lines = [
        f"# Window-to-window trend over {len(fills)} DEM fills and the draw-speed error (default mine)",
        "",
        "`.venv/bin/python benchmarks/bench_cave_fills.py run` then `report`. Fills: "
        + ", ".join(f"`{c}`" for c in FILLS)
        + (
            f"; draw speed: `{SLOW_DRAW}` (event_steps 1600 against 800, the first fill's seed)."
            if slow is not None
            else "; draw speed: the speed-accuracy study's error at event_steps 800 against 1600 "
            "(docs/speed_accuracy.md), √2 × the per-window error for a difference."
        ),
        "",
        f"| figure | mean {first} | mean {last} | sd between fills {first} / {last} | batch-means error "
        f"{first} / {last} | trend {last} − {first} | its error (fills, draw speed) | > 2 × error |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        lines.append(
            f"| {row['figure']} | {row[f'mean {first}']:.4g} | {row[f'mean {last}']:.4g} | "
            f"{row[f'sd between fills {first}']:.2g} / {row[f'sd between fills {last}']:.2g} | "
            f"{row[f'batch-means error {first} (mean of the runs)']:.2g} / "
            f"{row[f'batch-means error {last} (mean of the runs)']:.2g} | "
            f"{row['trend (last - first window), mean']:+.2g} | {row['trend error']:.2g} "
            f"({row['trend standard error over fills']:.2g}, {row['trend draw-speed difference']:.2g}) | "
            f"{'yes' if row['trend exceeds 2 x error'] else 'no'} |"
        )
    (RESULTS / "cave_fills.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("run", "report"))
    parser.add_argument("--slow-draw", action="store_true", help="also run the event_steps 1600 draw")
    args = parser.parse_args()
    run(args.slow_draw) if args.mode == "run" else report()


if __name__ == "__main__":
    main()
