"""Does the back-analysis's 95 % interval hold the true ξ on data the model did not make?

    .venv/bin/python benchmarks/bench_backanalysis_coverage.py [--config config/config.yaml]
        [--other-fill benchmarks/configs/default_2ranks.yaml] [--campaigns 100]

Both DEM runs must have finished (``snakemake --cores 2 results/<mine>/cave_energies.json
--configfile <file>`` for each). The fit model is the config's own (its DEM histories, its primary
PSD, its ore). Synthetic campaigns (two windows each, ξ = ``--xi``, default 0.05) are made with the
workflow's exact per-element prediction (:class:`cavefrag.hybrid.prediction.DrawnSector`, not the
binned model the fit runs), plus sieving noise (sd 0.01 of passing) and one discrepancy per row of the table:

* none (noise only), another DEM fill (``--other-fill``: another realisation of the same cave),
* the primary x50 10 % coarser or finer than the fit assumes,
* sieve sizes read 10 % small or large (reported size = 0.9 or 1.1 × true size),
* correlated sieving error (AR(1), 0.9 between neighbouring sieves),
* coarse sieves only (≥ 10 mm, as photo analysis gives).

Each campaign is fitted by the joint back-analysis (:func:`cavefrag.studies.joint_backanalysis.
fit_joint`, ξ with the primary x50 and the Hardin strength) and by the least-squares fit of ξ alone it
replaced (:func:`cavefrag.hybrid.backanalysis.fit_xi`). Per discrepancy and method: the coverage
(share of intervals that hold the true ξ, an open end counting as reaching its bound) with its binomial
standard error, and the median interval width (high / low). Writes
benchmarks/results/backanalysis_coverage.csv and .md and docs/figures/backanalysis_coverage.png.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from cavefrag.cave.keys import CaveDemKeys
from cavefrag.comminution import psd
from cavefrag.config import load_config
from cavefrag.hybrid.backanalysis import fit_xi, synthetic_measured
from cavefrag.hybrid.measured import MeasuredPSD
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.hybrid.synthetic import discrepant_sector
from cavefrag.hybrid.windows import reporting_windows
from cavefrag.studies.joint_backanalysis import fit_joint
from cavefrag.studies.joint_predictions import Campaign, PredictionGrid, least_squares_predictor
from cavefrag.studies.uncertainty.study import UncertaintyStudy

REPO = Path(__file__).resolve().parents[1]
NOISE_SD = 0.01
SIEVES_M = np.array([2.0, 1.5, 1.0, 0.75, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001])
COARSE_M = 0.01
FIT_WITH = ("primary_psd.x50_m", "ore.hardin.strength_pa")
CASES = {
    "none (noise only)": {},
    "another DEM fill": {"other_fill": True},
    "primary x50 +10 %": {"x50_factor": 1.1},
    "primary x50 −10 %": {"x50_factor": 0.9},
    "sieve sizes read 10 % small": {"size_factor": 0.9},
    "sieve sizes read 10 % large": {"size_factor": 1.1},
    "correlated sieving error (0.9)": {"correlation": 0.9},
    "coarse sieves only (≥ 10 mm)": {"coarse": True},
}


def histories_of(cfg: dict) -> tuple[Path, Path]:
    keys = CaveDemKeys.from_config(cfg)
    site = (REPO / "results" / "cave" / f"settle_{keys.settle_hash}" / f"draw_{keys.draw_hash}"
            / f"histories_{keys.histories_hash}")  # fmt: skip
    if not (site / "histories.h5").exists():
        raise SystemExit(f"{site}/histories.h5 is missing: run the DEM of this config first (module doc)")
    return site / "histories.h5", site / "draw_log.csv"


def sector_of(cfg: dict) -> DrawnSector:
    grid = psd.grid_from_config(cfg["size_classes"])
    return DrawnSector.from_files(*histories_of(cfg), grid, psd.primary_from_config(cfg["primary_psd"], grid),
                                  cfg["mine"], cfg["cave"])  # fmt: skip


def true_passing(
    sector: DrawnSector, cfg: dict, case: dict, sizes: np.ndarray, xi: float
) -> list[np.ndarray]:
    """Noise-free passing per window at the true sieve sizes (exact per-element prediction)."""
    made = discrepant_sector(sector, cfg["primary_psd"], case.get("x50_factor", 1.0), None)
    prediction = made.predict(CaveMaterial.from_config(cfg, xi=xi))
    return [psd.passing_at(sector.grid, row, sizes) for row in prediction.sector["drawpoint"]]


def run(args: argparse.Namespace) -> pd.DataFrame:
    cfg = load_config(REPO / args.config)
    windows = [w.label for w in reporting_windows(cfg["mine"]["report_months"])]
    study = UncertaintyStudy.prepare(
        cfg, windows, histories=histories_of(cfg)[0], draw_log=histories_of(cfg)[1]
    )
    priors = {item.key: item for item in study.inputs}
    started = time.perf_counter()
    grid = PredictionGrid.build(
        study.model, tuple(cfg["measured"]["xi_bounds"]), [priors[k] for k in FIT_WITH]
    )
    print(
        f"prediction grid: {grid.model_runs} model runs in {time.perf_counter() - started:.0f} s", flush=True
    )
    own, other = sector_of(cfg), sector_of(load_config(REPO / args.other_fill))
    rows = []
    for name, case in CASES.items():
        sizes = SIEVES_M[SIEVES_M >= COARSE_M] if case.get("coarse") else SIEVES_M
        clean = true_passing(other if case.get("other_fill") else own, cfg, case, sizes, args.xi)
        reported = sizes * case.get("size_factor", 1.0)
        for k in range(args.campaigns):
            measured = [
                synthetic_measured(
                    p, reported, NOISE_SD, 1000 * k + w, correlation=case.get("correlation", 0.0)
                )
                for w, p in enumerate(clean)
            ]
            campaigns = [Campaign(w, m.sizes_m, m.passing) for w, m in enumerate(measured)]
            joint = fit_joint(grid, campaigns)
            predict, _ = least_squares_predictor(study.model, campaigns)
            alone = fit_xi(predict, [MeasuredPSD(m.sizes_m, m.passing) for m in measured], grid.grid_upper_m,
                           bounds=grid.bounds)  # fmt: skip
            intervals = {
                "joint posterior": (joint.interval_low, joint.interval_high),
                "least squares, ξ alone": (alone.interval_low, alone.interval_high),
            }
            for method, (low, high) in intervals.items():
                low = grid.bounds[0] if low is None else low
                high = grid.bounds[1] if high is None else high
                rows.append({"discrepancy": name, "method": method, "campaign": k, "low": low,
                             "high": high, "covers": low <= args.xi <= high})  # fmt: skip
        done = pd.DataFrame(rows).query("discrepancy == @name").groupby("method")["covers"].mean()
        print(f"{name}: coverage {done.to_dict()} ({time.perf_counter() - started:.0f} s)", flush=True)
    return pd.DataFrame(rows)


def summarise(table: pd.DataFrame) -> pd.DataFrame:
    out = []
    for (name, method), group in table.groupby(["discrepancy", "method"], sort=False):
        p = group["covers"].mean()
        out.append({"discrepancy": name, "method": method, "campaigns": len(group), "coverage": p,
                    "coverage_se": math.sqrt(p * (1 - p) / len(group)),
                    "median_width_ratio": float(np.median(group["high"] / group["low"]))})  # fmt: skip
    return pd.DataFrame(out)


def write(summary: pd.DataFrame, out: Path, figure: Path, args: argparse.Namespace) -> None:
    lines = [
        "# Back-analysis coverage on data the model did not make",
        "",
        f"`benchmarks/bench_backanalysis_coverage.py --config {args.config} --other-fill {args.other_fill} "
        f"--campaigns {args.campaigns} --xi {args.xi}`: two windows per campaign, true ξ = {args.xi}, "
        f"noise sd {NOISE_SD} of passing, the fit model the config's. Coverage = share of 95 % intervals "
        "holding the true ξ (± its standard error); width = median high / low.",
        "",
        "| discrepancy | joint posterior: coverage | width | least squares, ξ alone: coverage | width |",
        "|---|---|---|---|---|",
    ]
    for name in CASES:
        part = summary[summary["discrepancy"] == name].set_index("method")
        j, a = part.loc["joint posterior"], part.loc["least squares, ξ alone"]
        lines.append(
            f"| {name} | {j.coverage:.2f} ± {j.coverage_se:.2f} | {j.median_width_ratio:.2g} | "
            f"{a.coverage:.2f} ± {a.coverage_se:.2f} | {a.median_width_ratio:.2g} |"
        )
    out.parent.joinpath(out.name + ".md").write_text("\n".join(lines) + "\n")
    summary.to_csv(out.parent / (out.name + ".csv"), index=False)
    fig, (left, right) = plt.subplots(1, 2, figsize=(12.0, 5.0), constrained_layout=True)
    y = np.arange(len(CASES))
    for offset, (method, colour) in zip(
        (-0.2, 0.2), (("joint posterior", "C0"), ("least squares, ξ alone", "C1")), strict=True
    ):
        part = summary[summary["method"] == method].set_index("discrepancy").loc[list(CASES)]
        left.barh(
            y + offset, part["coverage"], height=0.38, xerr=part["coverage_se"], color=colour, label=method
        )
        right.barh(y + offset, part["median_width_ratio"], height=0.38, color=colour, label=method)
    for ax in (left, right):
        ax.set_yticks(y, list(CASES))
        ax.invert_yaxis()
    left.axvline(0.95, color="black", ls="--", lw=1, label="nominal 0.95")
    left.axvline(0.90, color="C3", ls=":", lw=1.5, label="acceptance 0.90")
    left.set_xlabel(f"coverage of the 95 % interval of ξ (share of {args.campaigns} campaigns, -)")
    left.set_xlim(0.0, 1.0)
    left.legend(fontsize="small", loc="lower left")
    right.set_xscale("log")
    right.set_xlabel("median interval width, high / low (-)")
    right.set_yticklabels([])
    fig.suptitle(
        f"Back-analysis of ξ on synthetic campaigns with model discrepancy (default mine, true ξ = {args.xi})"
    )
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=150)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--other-fill", default="benchmarks/configs/default_2ranks.yaml")
    parser.add_argument("--campaigns", type=int, default=100)
    parser.add_argument("--xi", type=float, default=0.05, help="the true ξ of the campaigns")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "backanalysis_coverage")
    parser.add_argument(
        "--figure", type=Path, default=REPO / "docs" / "figures" / "backanalysis_coverage.png"
    )
    args = parser.parse_args()
    if args.campaigns < 1:
        parser.error("--campaigns must be ≥ 1")
    if not 0.0 < args.xi <= 1.0:
        parser.error("--xi must lie in (0, 1]")
    table = run(args)
    summary = summarise(table)
    write(summary, args.out, args.figure, args)
    print(args.out.parent.joinpath(args.out.name + ".md").read_text())


if __name__ == "__main__":
    main()
