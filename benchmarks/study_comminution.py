"""Comminution convergence study: drawpoint PSDs against the sieve ratio and the energy bins.

    .venv/bin/python benchmarks/study_comminution.py [--histories results/cave/.../histories.h5]
        [--draw-log .../draw_log.csv] [--elements 100000] [--config config/config.yaml] [--xi 0.05]

With ``--histories``, the drawn elements of that cave draw (its draw log defaults to the
``draw_log.csv`` beside it), windowed by ``mine.report_months``, exactly as workflow/scripts/cave_hybrid.py
loads them; otherwise a synthetic draw like benchmarks/bench_comminution.py's (each element its own
fall height, σ, Γ, σ_oct and e; draw months spread evenly over the reporting windows). Knob values
come from ``speed_accuracy.comminution`` of the config. Writes benchmarks/results/comminution_study.csv.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.comminution import psd
from cavefrag.config import load_config
from cavefrag.core.files import write_dataframe_csv
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial, ElementLoading
from cavefrag.hybrid.windows import element_loading, reporting_windows, window_index
from cavefrag.studies.comminution_study import DEFAULT_KNOB_VALUES, comminution_study

HERE = Path(__file__).resolve().parent


def synthetic_draw(
    n: int, report_months: list[float], seed: int = 42
) -> tuple[ElementLoading, NDArray[np.float64], NDArray[np.int64], int]:
    """A broad random loading of ``n`` elements (as bench_comminution.py), masses (kg) and windows."""
    rng = np.random.default_rng(seed)
    loading = ElementLoading.random_spread(n, rng)
    windows = reporting_windows(report_months)
    months = rng.uniform(0.0, windows[-1].end_month, n)
    return loading, rng.uniform(0.5, 1.5, n), window_index(months, windows), len(windows)


def drawn_elements(
    histories: Path, draw_log: Path, cfg: dict[str, Any]
) -> tuple[ElementLoading, NDArray[np.float64], NDArray[np.int64], int]:
    """The drawn elements of a cave draw with their own loadings, masses (kg) and reporting windows."""
    grid = psd.grid_from_config(cfg["size_classes"])
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    sector = DrawnSector.from_files(histories, draw_log, grid, primary, cfg["mine"], cfg["cave"])
    loading = element_loading(sector.drawn, sector.void_ratio)
    masses = sector.drawn["mass_kg"].to_numpy(float)
    return loading, masses, sector.drawn["window"].to_numpy(np.int64), len(sector.windows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=HERE.parent / "config" / "config.yaml")
    parser.add_argument("--histories", type=Path, help="histories.h5 of a cave draw (else a synthetic draw)")
    parser.add_argument("--draw-log", type=Path, help="its draw log (default: draw_log.csv beside it)")
    parser.add_argument("--elements", type=int, default=100_000, help="elements of the synthetic draw")
    parser.add_argument("--xi", type=float, help="shear efficiency ξ (default: cave.shear_efficiency_xi)")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "comminution_study.csv")
    args = parser.parse_args()

    cfg = load_config(args.config)
    material = CaveMaterial.from_config(cfg, xi=args.xi)
    if args.histories is not None:
        draw_log = args.draw_log or args.histories.with_name("draw_log.csv")
        loading, masses, groups, n_groups = drawn_elements(args.histories, draw_log, cfg)
        source = f"cave histories {args.histories}"
    else:
        loading, masses, groups, n_groups = synthetic_draw(args.elements, cfg["mine"]["report_months"])
        source = f"synthetic draw of {args.elements} elements"
    knob_values = cfg.get("speed_accuracy", {}).get("comminution", DEFAULT_KNOB_VALUES)
    table = comminution_study(
        loading, masses, groups, n_groups, cfg["size_classes"], cfg["primary_psd"], material, knob_values
    )
    write_dataframe_csv(args.out, table)
    with pd.option_context("display.width", 200, "display.max_columns", None):
        print(f"{source}, {masses.size} elements in {n_groups} windows")
        print(table.to_string(index=False))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
