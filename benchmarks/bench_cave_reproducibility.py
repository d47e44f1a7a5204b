"""Is the cave DEM the same on any machine? The fill at 1, 2 and 4 MPI ranks, and the drawpoint PSD of
1 against 2 ranks beside the scatter between two fill seeds.

    .venv/bin/python benchmarks/bench_cave_reproducibility.py fill [--ranks 1 2 4]
    .venv/bin/python benchmarks/bench_cave_reproducibility.py psd

``fill``: for the default and the CI sector, the settle deck is cut after the fill and the first
top-up layer are read in (``read_data … add``) and written back with ``run 0``; the element count
and the dump text (IDs, radii, masses, positions, %.17g) are compared between the rank counts.
Writes benchmarks/results/cave_fill_ranks.csv.

``psd``: reads the drawpoint PSDs (sector mean, every window) of three finished Snakemake runs of the
default mine — 1 rank (``config/config.yaml``), 2 ranks (``benchmarks/configs/default_2ranks.yaml``)
and another fill seed on 1 rank (``benchmarks/configs/default_seed2.yaml``); run them first with

    snakemake --cores 2 results/<mine>/cave_energies.json --configfile <file>

The largest difference of cumulative passing over the sieves (percentage points) and of P50 and P80
(%) per window: 2 vs 1 rank (what the decomposition changes: floating-point summation order, so
the trajectories part after the fill) against seed vs seed (a second realisation). Writes
benchmarks/results/cave_rank_vs_seed.csv and .md.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from cavefrag.cave.deck import (
    SETTLE_FILES,
    TEMPLATE,
    deck_values,
    fill_count,
    layer_size,
    write_element_files,
)
from cavefrag.cave.keys import settle_params
from cavefrag.cave.packing import SETTLE_STREAM
from cavefrag.cave.runs import write_meshes
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.config import load_config
from cavefrag.hybrid.windows import reporting_windows
from cavefrag.liggghts.decks import render_template, write_deck
from cavefrag.liggghts.runner import run_liggghts

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
READ_BACK = (
    "read_data top_up/settle_0.data add\nrun 0\nwrite_dump all custom read_back.txt id radius mass x y z "
    "modify sort id format '%d" + " %.17g" * 5 + "'\n"
)
REFERENCE = "1 rank"
RUNS = {REFERENCE: "config/config.yaml", "2 ranks": "benchmarks/configs/default_2ranks.yaml",
        "seed 20232": "benchmarks/configs/default_seed2.yaml"}  # fmt: skip


def fill_read_back(config: str, ranks: list[int]) -> list[dict]:
    setup = CaveSetup.from_config(settle_params(load_config(REPO / config)))
    rows, texts = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        write_meshes(setup, base)
        write_element_files(setup, base, SETTLE_STREAM)
        text = render_template(TEMPLATE, "settle", deck_values(setup, SETTLE_FILES))
        write_deck(base / "fill.in", text[: text.index('print "CAVEFRAG filled_atoms $(atoms)"')] + READ_BACK)
        for n in ranks:
            work = Path(tmp) / f"ranks_{n}"
            shutil.copytree(base, work)
            run_liggghts(work / "fill.in", work, work / "log.txt", ranks=n)
            texts[n] = (work / "read_back.txt").read_text()
            count = len(texts[n][texts[n].index("ITEM: ATOMS") :].splitlines()) - 1
            rows.append({
                "config": config, "ranks": n, "elements_read": count,
                "elements_written": fill_count(setup) + layer_size(setup),
                "identical_to_first_rank_count": texts[n] == texts[ranks[0]],
            })  # fmt: skip
    return rows


def window_psds(config: str) -> dict[str, tuple[psd.SizeGrid, np.ndarray]]:
    cfg = load_config(REPO / config)
    folder = REPO / "results" / cfg["mine"]["name"] / "psd"
    out = {}
    for window in reporting_windows(cfg["mine"]["report_months"]):
        grid, retained = read_psd_csv(folder / f"drawpoint_{window.label}.csv")
        out[window.label] = (grid, retained)
    return out


def differences(a: tuple[psd.SizeGrid, np.ndarray], b: tuple[psd.SizeGrid, np.ndarray]) -> dict[str, float]:
    (grid, ra), (_, rb) = a, b
    pa, pb = psd.passing(ra), psd.passing(rb)
    p50 = [psd.size_at_passing(grid, r, 0.5) for r in (ra, rb)]
    p80 = [psd.size_at_passing(grid, r, 0.8) for r in (ra, rb)]
    return {
        "max_passing_difference_pp": float(100.0 * np.max(np.abs(pa - pb))),
        "p50_difference_pct": float(100.0 * abs(p50[0] - p50[1]) / p50[1]),
        "p80_difference_pct": float(100.0 * abs(p80[0] - p80[1]) / p80[1]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("what", choices=["fill", "psd"])
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 4])
    args = parser.parse_args()
    out = HERE / "results"
    if args.what == "fill":
        rows = [
            row
            for config in ("config/config.yaml", "config/ci.yaml")
            for row in fill_read_back(config, args.ranks)
        ]
        table = pd.DataFrame(rows)
        table.to_csv(out / "cave_fill_ranks.csv", index=False)
        print(table.to_string(index=False))
        return
    psds = {name: window_psds(config) for name, config in RUNS.items()}
    rows = []
    for window in psds[REFERENCE]:
        for label, other in (("2 vs 1 rank", "2 ranks"), ("seed vs seed (1 rank)", "seed 20232")):
            rows.append(
                {
                    "window": window,
                    "comparison": label,
                    **differences(psds[other][window], psds[REFERENCE][window]),
                }
            )
    table = pd.DataFrame(rows)
    table.to_csv(out / "cave_rank_vs_seed.csv", index=False)
    lines = [
        "# Drawpoint PSD (sector mean): 2 vs 1 MPI rank beside two fill seeds",
        "",
        "The default mine's 12-month draw, three finished Snakemake runs: "
        + "; ".join(f"{name}: `{config}`" for name, config in RUNS.items())
        + ". Largest difference of cumulative passing over the sieves, and of P50 and P80 (relative "
        "to the 1-rank run). One pair each: each number is one sample of the scatter.",
        "",
        "| window | comparison | max Δ passing (pp) | Δ P50 | Δ P80 |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {r.window} | {r.comparison} | {r.max_passing_difference_pp:.2g} | {r.p50_difference_pct:.2g} % "
        f"| {r.p80_difference_pct:.2g} % |"
        for r in table.itertuples()
    ]
    (out / "cave_rank_vs_seed.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
