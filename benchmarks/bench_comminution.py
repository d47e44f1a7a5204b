"""Time the full comminution chain for many material elements, each with its own energies.

    .venv/bin/python benchmarks/bench_comminution.py [--elements 100000] [--classes 40]
        [--bins 8 16 32 64 128 256]

Chain per element: impact (own fall height) → shear (own σ, Γ) → Hardin compression (own σ_oct, e),
then the mass-weighted drawpoint blend and the default config's handling circuit. Vectorised over
elements (no Python loop over elements). Writes benchmarks/results/comminution.csv.

Then the reporting-window blend (``window_products``, two windows) one product per element against
energy bins: best-of-repeats time of each and the drawpoint errors of the bins against the exact
blend (largest over the windows). Writes benchmarks/results/comminution_bins.csv.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
import pandas as pd

from cavefrag.comminution.circuit import build_flowsheet, run_flowsheet
from cavefrag.comminution.psd import SQRT2, SizeGrid, passing, rosin_rammler, size_at_passing
from cavefrag.config import load_config
from cavefrag.hybrid.products import CaveMaterial, ElementLoading, cave_products, mass_weighted_mean
from cavefrag.hybrid.windows import window_products

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, default=100_000)
    parser.add_argument("--classes", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--bins", type=int, nargs="*", default=[8, 16, 32, 64, 128, 256])
    parser.add_argument("--out", type=Path, default=HERE / "results" / "comminution.csv")
    parser.add_argument("--bins-out", type=Path, default=HERE / "results" / "comminution_bins.csv")
    args = parser.parse_args()

    cfg = load_config(HERE.parent / "config" / "config.yaml")
    grid = SizeGrid(cfg["size_classes"]["top_m"] / SQRT2 ** np.arange(args.classes))
    primary = rosin_rammler(grid, cfg["primary_psd"]["x50_m"], cfg["primary_psd"]["n"])
    material = CaveMaterial.from_config(cfg)
    devices = build_flowsheet(cfg["circuit"]["devices"], material.ore)
    rng = np.random.default_rng(42)
    n = args.elements
    loading = ElementLoading.random_spread(n, rng)
    masses = rng.uniform(0.5, 1.5, n)

    rows = []
    for repeat in range(args.repeats):
        t0 = time.perf_counter()
        products = cave_products(grid, primary, loading, material)
        t1 = time.perf_counter()
        drawpoint = mass_weighted_mean(products["drawpoint"], masses)
        stages = run_flowsheet(grid, drawpoint, devices)
        t2 = time.perf_counter()
        worst = float(np.max(np.abs(products["drawpoint"].sum(axis=1) - 1.0)))
        rows.append(
            {
                "repeat": repeat,
                "elements": n,
                "size_classes": grid.n,
                "cave_stages_s": t1 - t0,
                "blend_and_circuit_s": t2 - t1,
                "total_s": t2 - t0,
                "elements_per_s": n / (t2 - t0),
                "max_mass_error": worst,
                "sag_feed_p80_m": float(np.interp(0.8, np.cumsum(stages[-1][1][::-1]), grid.upper_m[::-1])),
                "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
            }
        )
        print(f"repeat {repeat}: {rows[-1]['total_s']:.2f} s ({rows[-1]['elements_per_s']:.0f} elements/s)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(args.out, index=False)
    print(f"wrote {args.out}")
    if args.bins:
        windows = rng.integers(0, 2, n)
        bench_bins(grid, primary, loading, material, masses, windows, args.bins, args.repeats, args.bins_out)


def bench_bins(
    grid: SizeGrid,
    primary: np.ndarray,
    loading: ElementLoading,
    material: CaveMaterial,
    masses: np.ndarray,
    windows: np.ndarray,
    bin_counts: list[int],
    repeats: int,
    out: Path,
) -> None:
    """Best-of-``repeats`` time of the two-window blend, exact and binned, and the bins' errors."""
    rows = []
    exact = None
    for bins in [None, *bin_counts]:
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = window_products(grid, primary, loading, material, masses, windows, 2, energy_bins=bins)
            times.append(time.perf_counter() - t0)
        drawpoint = result["drawpoint"]
        exact = drawpoint if bins is None else exact
        row = {"energy_bins": 0 if bins is None else bins, "elements": masses.size, "size_classes": grid.n}
        row["best_s"] = min(times)
        row["passing_error_pp"] = float(100.0 * np.max(np.abs(passing(drawpoint) - passing(exact))))
        for name, fraction in (("p50_error", 0.5), ("p80_error", 0.8)):
            row[name] = max(
                abs(size_at_passing(grid, own, fraction) / size_at_passing(grid, ref, fraction) - 1.0)
                for own, ref in zip(drawpoint, exact, strict=True)
            )
        rows.append(row)
        print(
            f"energy_bins {row['energy_bins']:4d}: {row['best_s']:.3f} s, "
            f"passing {row['passing_error_pp']:.3g} pp, P50 {100 * row['p50_error']:.3g} %, "
            f"P80 {100 * row['p80_error']:.3g} %"
        )
    pd.DataFrame(rows).to_csv(out, index=False)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
