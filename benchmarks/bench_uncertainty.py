"""Speed and accuracy of the uncertainty study on a mine's own DEM histories (run the mine first).

    .venv/bin/python benchmarks/bench_uncertainty.py [--config config/config.yaml]
        [--results results] [--bins 8 16 32 64 128 256] [--subset 64] [--convergence 256 1024 4096]

1. Time of the config's study (its base samples, its element bins): sampling, propagation through
   the cave stages and the circuit, and the Sobol indices.
2. Element bins against per-element products on a subset of the sample rows (the first ``--subset``
   band rows): the largest passing error (percentage points, any window, stage and sieve) and the
   largest relative error of the last window's drawpoint and SAG-feed P80, and the time per model run.
3. Sobol indices of the three forecasts at several base sample counts (convergence).

Writes benchmarks/results/uncertainty.csv (1 and 2), uncertainty_convergence.csv (3) and
docs/figures/sobol_convergence.png. Benchmarks are not tests: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from cavefrag.cave.keys import CaveDemKeys
from cavefrag.config import load_config
from cavefrag.studies.uncertainty.propagation import STATISTICS, propagate
from cavefrag.studies.uncertainty.sampling import InputSamples
from cavefrag.studies.uncertainty.study import (
    SENSITIVITY_OUTPUTS,
    UncertaintyStudy,
    output_values,
    sobol_indices,
)

HERE = Path(__file__).resolve().parent


def study_for(cfg: dict, results: Path, bins: int | str | None) -> UncertaintyStudy:
    keys = CaveDemKeys.from_config(cfg)
    histories = results / "cave" / f"settle_{keys.settle_hash}" / f"draw_{keys.draw_hash}"
    histories = histories / f"histories_{keys.histories_hash}"
    mine = results / cfg["mine"]["name"]

    def read(path: Path) -> dict | None:
        return json.loads(path.read_text()) if path.exists() else None

    return UncertaintyStudy.prepare(
        cfg,
        [],
        histories=histories / "histories.h5",
        draw_log=histories / "draw_log.csv",
        xi_b=read(mine / "shear_cell" / "xi_b.json"),
        backanalysis=read(mine / "xi_backanalysis.json"),
        element_bins=bins,
    )


def subset(samples: InputSamples, rows: int) -> InputSamples:
    keep = samples.band_rows[:rows]
    return InputSamples(samples.keys, samples.values[keep], np.arange(keep.size), samples.problem, rows // 2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=HERE.parent / "config" / "config.yaml")
    parser.add_argument("--results", type=Path, default=Path("results"))
    parser.add_argument("--bins", type=int, nargs="*", default=[8, 16, 32, 64, 128, 256])
    parser.add_argument("--subset", type=int, default=64)
    parser.add_argument("--convergence", type=int, nargs="*", default=[256, 1024, 4096])
    parser.add_argument("--out", type=Path, default=HERE / "results" / "uncertainty.csv")
    parser.add_argument(
        "--convergence-out", type=Path, default=HERE / "results" / "uncertainty_convergence.csv"
    )
    parser.add_argument(
        "--figure", type=Path, default=HERE.parent / "docs" / "figures" / "sobol_convergence.png"
    )
    args = parser.parse_args()
    cfg = load_config(args.config)
    section = cfg["uncertainty"]
    oversize = cfg["cave"]["oversize_m"]
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    rows = []

    # 1. the config's study, timed as the workflow runs it
    t0 = time.perf_counter()
    study = study_for(cfg, args.results, "config")
    samples = study.sample()
    t1 = time.perf_counter()
    result = propagate(study.model, samples, oversize)
    t2 = time.perf_counter()
    for stage, statistic in SENSITIVITY_OUTPUTS:
        sobol_indices(
            samples, output_values(result, stage, statistic), section["confidence_level"], section["seed"]
        )
    t3 = time.perf_counter()
    rows.append(
        {
            "case": "config study",
            "element_bins": section["element_bins"],
            "loading_pairs": study.model.pairs.count,
            "drawn_elements": study.model.elements.masses_kg.size,
            "base_samples": section["samples"],
            "model_runs": samples.values.shape[0],
            "seconds_prepare_and_sample": t1 - t0,
            "seconds_propagate": t2 - t1,
            "seconds_sobol": t3 - t2,
            "seconds_total": t3 - t0,
            "ms_per_model_run": 1e3 * (t2 - t1) / samples.values.shape[0],
            "machine": machine,
        }
    )
    print(rows[-1])

    # 2. bins against per-element products on a subset of rows
    few = subset(samples, args.subset)
    exact_study = study_for(cfg, args.results, None)
    t0 = time.perf_counter()
    exact = propagate(exact_study.model, few, oversize)
    exact_ms = 1e3 * (time.perf_counter() - t0) / few.values.shape[0]
    rows.append(
        {
            "case": "per element",
            "element_bins": None,
            "loading_pairs": exact_study.model.pairs.count,
            "model_runs": few.values.shape[0],
            "ms_per_model_run": exact_ms,
            "machine": machine,
        }
    )
    p80 = STATISTICS.index("p80_m")
    stages = exact.stage_names
    for bins in args.bins:
        binned_study = study_for(cfg, args.results, bins)
        t0 = time.perf_counter()
        binned = propagate(binned_study.model, few, oversize)
        ms = 1e3 * (time.perf_counter() - t0) / few.values.shape[0]
        errors = {}
        for stage in ("drawpoint", "sag_feed"):
            k = stages.index(stage)
            got, ref = binned.statistics[:, -1, k, p80], exact.statistics[:, -1, k, p80]
            errors[f"p80_{stage}_relative_error_max"] = float(np.max(np.abs(got / ref - 1.0)))
        rows.append(
            {
                "case": "bins vs per element",
                "element_bins": bins,
                "loading_pairs": binned_study.model.pairs.count,
                "model_runs": few.values.shape[0],
                "ms_per_model_run": ms,
                "passing_error_pp_max": 100.0 * float(np.abs(binned.band_passing - exact.band_passing).max()),
                **errors,
                "machine": machine,
            }
        )
        print(rows[-1])
    pd.DataFrame(rows).to_csv(args.out, index=False)

    # 3. convergence of the Sobol indices
    conv = []
    for base in args.convergence:
        samples = study.sample(base)
        t0 = time.perf_counter()
        result = propagate(study.model, samples, oversize)
        seconds = time.perf_counter() - t0
        for stage, statistic in SENSITIVITY_OUTPUTS:
            y = output_values(result, stage, statistic)
            indices = sobol_indices(samples, y, section["confidence_level"], section["seed"])
            for k, key in enumerate(samples.keys):
                conv.append(
                    {
                        "base_samples": base,
                        "model_runs": samples.values.shape[0],
                        "seconds": seconds,
                        "stage": stage,
                        "statistic": statistic,
                        "input": key,
                        **{name: float(values[k]) for name, values in indices.items()},
                    }
                )
        print(base, "samples", seconds, "s")
    table = pd.DataFrame(conv)
    table.to_csv(args.convergence_out, index=False)
    convergence_chart(table, args.figure)


def convergence_chart(table: pd.DataFrame, path: Path) -> None:
    """Total index of each forecast's three largest inputs against the base sample count, with CIs."""
    groups = list(table.groupby(["stage", "statistic"], sort=False))
    fig, axes = plt.subplots(1, len(groups), figsize=(4.5 * len(groups), 3.8), constrained_layout=True)
    largest = table["base_samples"].max()
    for ax, ((stage, statistic), rows) in zip(np.atleast_1d(axes), groups, strict=True):
        top = rows[rows["base_samples"] == largest].sort_values("ST", ascending=False)["input"].head(3)
        for k, key in enumerate(top):
            line = rows[rows["input"] == key].sort_values("base_samples")
            ax.errorbar(
                line["base_samples"],
                line["ST"],
                yerr=line["ST_conf"],
                marker="o",
                capsize=3,
                color=f"C{k}",
                label=f"{key} ST",
            )
            ax.errorbar(
                line["base_samples"],
                line["S1"],
                yerr=line["S1_conf"],
                marker="s",
                ls="--",
                capsize=3,
                color=f"C{k}",
                alpha=0.6,
                label=f"{key} S1",
            )
        ax.set_xscale("log", base=2)
        ax.set_xlabel("Sobol base samples N (model runs N (D + 2))")
        ax.set_ylabel("Sobol index (-)")
        ax.set_title(f"{stage.replace('_', ' ')} {statistic}", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=150)
    plt.close(fig)


if __name__ == "__main__":
    main()
