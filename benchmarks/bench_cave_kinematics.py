"""Flow kinematics of isolated draw in the cave DEM against the kinematic model (Nedderman & Tüzün 1979).

    .venv/bin/python benchmarks/bench_cave_kinematics.py [--cases 1.0:40 1.5:40 1.5:60 1.5:60:13.8 2.0:60]
        [--months 2.0] [--transient 0.25] [--ranks 2] [--workdir /tmp/cave_kinematics] [--reuse]

The kinematic model gives the vertical velocity below a point sink as v(r, z) ∝ exp(−r²/(4Bz)) / (4πBz)
in 3-D: a Gaussian in each horizontal direction of variance σ² = 2Bz, B the diffusion length. Each
case (element radius R, side L of a square walled sector) has ONE drawpoint under 60 m of caved column
over the default 12 m drawbell; it is settled with ``run_settle`` and drawn with ``run_draw`` for
``--months`` (``mine.report_months``: the same mass for every case), sampled at every extraction event.

Measurement. After the transient (the first ``--transient`` months) the vertical displacement of every
element over every sample interval is binned by its mid-interval height z above the opening (z = 0;
bins of ``DZ_M`` from the apex level up to the top-up layer) and its distance r from the drawpoint
axis (bins of ``imz.DR_M``). The bin means pooled over the N intervals of the window, times N, are the
downward displacement Δz(r, z) over the window at a fixed point (Eulerian, so elements that cross a
bin or are drawn during the window do not bias it). At each height two profiles are fitted, weighted
by the bins' standard errors:

* the free Gaussian Δz(r) = A exp(−r²/2σ²) over r ≤ L/2 (the distance to the nearest wall);
* the walled kinematic model A Gx(x) Gy(y), G a sum over the source's images in the four walls (the
  model's wall condition, no horizontal velocity u = −B ∂v/∂x = 0, reflects the Gaussian), averaged
  over each radial bin's element positions, over all radial bins (corners included).

Then σ² = 2B(z − z0) is fitted (``FITS``) over the heights the criteria of :func:`select_heights` keep:
``B_m``, the free Gaussian at heights clear of the walls (its fitted Δz at r = L/2 below
``WALL_FRACTION`` of A); ``walled_B_m``, the walled model at every height whose σ is determined (σ ≤
L/2, the whole column); ``low_B_m``, the walled model up to ``LOW_TOP_M`` (the lower column, the same
heights for every case). B's uncertainty ``*_B_block_se_m`` is the spread of the same fit over
``BLOCKS`` consecutive sub-windows (the regression's own ``*_B_fit_se_m`` is also written). The DEM
opening is widened to 3 largest-element diameters (``MIN_OPENING_DIAMETERS``): it scales with R unless
a case sets it.

Writes benchmarks/results/cave_kinematics.csv (one row per case and height, with the fitted B per case)
and cave_kinematics.png (left: Δz(r) at several heights with the fitted profiles for one case; right:
σ² against z with the linear fits for every case). The DEM runs live in ``--workdir``; ``--reuse``
re-analyses finished runs there without running LIGGGHTS again (the wall times are the stored ones).
The measurement is in ``cave_kinematics_fits.py``, the chart in ``cave_kinematics_plot.py``.
Nothing is asserted: this is a measurement.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np
import pandas as pd
from cave_kinematics_fits import FITS, Case, binned_displacement, block_b, fit_b, fit_heights, imz_width
from cave_kinematics_plot import plot

from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config

HERE = Path(__file__).resolve().parent
COLUMN_HEIGHT_M = 60.0
CASES = ("1.0:40", "1.5:40", "1.5:60", "1.5:60:13.8", "2.0:60")
"""Element radius R (m) : side L of the square walled sector (m). 60 m is the schema's largest drawpoint
spacing; R = 1 m runs in a 40 m sector (a 60 m one holds 27 900 elements, whose settle alone took over
10 minutes on 2 shared cores), and R = 1.5 m in both sizes shows what the sector size does. A third
field sets ``cave.sector.opening_m`` (m): R = 1.5 m with the 13.8 m opening that R = 2 m gets separates
the element size from the opening, which is otherwise 3 largest-element diameters."""
IMZ_HEIGHT_M = 30.0
"""Height (bin centre) at which the IMZ widths are compared."""


def make_case(
    radius_m: float,
    side_m: float,
    months: float,
    settle_s: float,
    event_steps: int,
    opening_m: float | None = None,
) -> Case:
    cfg = copy.deepcopy(load_config(HERE.parent / "config" / "config.yaml"))
    cfg["cave"]["sector"].update(
        drawpoints_x=1,
        drawpoints_y=1,
        spacing_x_m=side_m,
        spacing_y_m=side_m,
        column_height_m=COLUMN_HEIGHT_M,
        boundary="walls",
        element_radius_m=radius_m,
    )
    if opening_m:
        cfg["cave"]["sector"]["opening_m"] = opening_m
    cfg["cave"]["dem"]["settle_s"] = settle_s
    cfg["cave"]["draw"].update(sample_every_events=1, event_steps=event_steps)
    cfg["mine"]["report_months"] = [months]
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    return Case(radius_m, side_m, opening_m, setup, cfg)


def run_case(case: Case, root: Path, ranks: int, reuse: bool) -> dict:
    """Settle and draw (or, with ``reuse``, read the stored summary of a finished run of the same values)."""
    work = root / case.name
    summary_path = work / "summary.json"
    key = json.dumps({"settle": settle_params(case.cfg), "draw": draw_params(case.cfg)}, sort_keys=True)
    if reuse and summary_path.exists():
        stored = json.loads(summary_path.read_text())
        if stored.get("key") == key:
            return stored
        print(f"{case.name}: the stored run has other parameters, running again")
    work.mkdir(parents=True, exist_ok=True)
    load_before = os.getloadavg()[0]
    t0 = time.perf_counter()
    settle = run_settle(case.setup, work, work / "settle.log", ranks=ranks)
    t1 = time.perf_counter()
    print(f"{case.name}: settled {settle['elements']} elements in {t1 - t0:.0f} s", flush=True)
    draw = run_draw(case.setup, work, work, work / "draw.log", ranks=ranks)
    t2 = time.perf_counter()
    print(f"{case.name}: drew {draw['events']} events in {t2 - t1:.0f} s", flush=True)
    stored = {
        "key": key,
        "ranks": ranks,
        "settle_wall_s": t1 - t0,
        "draw_wall_s": t2 - t1,
        "load_before": load_before,
        "load_after": os.getloadavg()[0],
        "settle": settle,
        "draw": draw,
    }
    summary_path.write_text(json.dumps(stored, indent=1, default=str))
    return stored


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", default=list(CASES), help="R:L or R:L:opening (m)")
    parser.add_argument("--months", type=float, default=2.0, help="months drawn (mine.report_months)")
    parser.add_argument("--transient", type=float, default=0.25, help="months left out before the window")
    parser.add_argument("--settle-s", type=float, default=30.0)
    parser.add_argument("--event-steps", type=int, default=400)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--show", default="R1.50_L60", help="case of the left panel")
    parser.add_argument("--workdir", type=Path, default=Path("/tmp/cave_kinematics"))
    parser.add_argument("--reuse", action="store_true", help="re-analyse finished runs in --workdir")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "cave_kinematics.csv")
    args = parser.parse_args()

    cases, tables, binned, fits = {}, {}, {}, {}
    for spec in args.cases:
        radius, side, *opening = (float(v) for v in spec.split(":"))
        case = make_case(radius, side, args.months, args.settle_s, args.event_steps, *opening)
        cases[case.name] = case
        run = run_case(case, args.workdir, args.ranks, args.reuse)
        work = args.workdir / case.name
        data = binned[case.name] = binned_displacement(case, work, args.transient)
        table = fit_heights(case, data)
        f = fits[case.name] = {
            name: fit_b(table, prefix, table[heights]) for name, (prefix, heights, _) in FITS.items()
        }
        blocks = block_b(case, work, *data["months"], table)
        early = fit_heights(case, binned_displacement(case, work, 0.0, args.transient))
        d = 2.0 * radius
        at = table[table["z_m"] == IMZ_HEIGHT_M].iloc[0]
        extra = {
            "window_start_month": data["months"][0],
            "window_end_month": data["months"][1],
            "n_intervals": data["n_intervals"],
            "drawn_solid_window_m3": data["drawn_solid_m3"],
            "settled_elements": run["settle"]["elements"],
            "drawn_elements": data["drawn_elements"],
            "drawn_t": data["drawn_kg"] / 1000.0,
            "events": run["draw"]["events"],
            "settle_wall_s": run["settle_wall_s"],
            "draw_wall_s": run["draw_wall_s"],
            "load_before": run.get("load_before", np.nan),
            "timestep_s": case.setup.timestep_s,
            "ranks": run.get("ranks", args.ranks),
            "imz_width_at_z_m": IMZ_HEIGHT_M,
            "imz_width_m": imz_width(at["walled_sigma_m"]),
            "imz_width_d": imz_width(at["walled_sigma_m"]) / d,
            "transient_walled_sigma2_m2": early["walled_sigma2_m2"].to_numpy(),
            "transient_walled_fit_r2": early["walled_fit_r2"].to_numpy(),
        }
        for name, (_, _, out_prefix) in FITS.items():
            fit, spread = f[name], np.asarray(blocks[name], dtype=float)
            fit["blocks"] = spread
            n_ok = int(np.isfinite(spread).sum())
            fit["block_se"] = float(np.nanstd(spread, ddof=1) / math.sqrt(n_ok)) if n_ok > 1 else np.nan
            extra.update(
                {
                    f"{out_prefix}B_m": fit["B_m"],
                    f"{out_prefix}B_over_d": fit["B_m"] / d,
                    f"{out_prefix}B_fit_se_m": fit["B_fit_se_m"],
                    f"{out_prefix}B_block_se_m": fit["block_se"],
                    f"{out_prefix}B_blocks_m": " ".join(f"{b:.2f}" for b in spread),
                    f"{out_prefix}z0_m": fit["z0_m"],
                    f"{out_prefix}sigma2_line_r2": fit["r2"],
                    f"{out_prefix}heights_fitted": fit["heights"],
                }
            )
        tables[case.name] = table.assign(**extra)
        print(
            f"{case.label}: {run['settle']['elements']} elements, "
            f"opening {case.setup.geometry.opening_m:.2f} m; IMZ width at z = {IMZ_HEIGHT_M:g} m: "
            f"{extra['imz_width_m']:.1f} m = {extra['imz_width_d']:.1f} d"
        )
        for name, what in (
            ("free", "free Gaussian"),
            ("walled", "walled model"),
            ("low", "walled, z ≤ 30 m"),
        ):
            fit = f[name]
            print(
                f"   {what}: B = {fit['B_m']:.2f} ± {fit['block_se']:.2f} m "
                f"(fit ± {fit['B_fit_se_m']:.2f}) = {fit['B_m'] / d:.2f} d, z0 = {fit['z0_m']:.1f} m, "
                f"R² = {fit['r2']:.3f} over {fit['heights']} heights; "
                f"blocks {np.round(fit['blocks'], 2).tolist()}"
            )
        with pd.option_context("display.width", 250, "display.max_columns", 40, "display.precision", 3):
            print(
                tables[case.name][
                    [
                        "z_m",
                        "n_elements",
                        "A_m",
                        "sigma2_m2",
                        "sigma2_se_m2",
                        "fit_r2",
                        "wall_measured_fraction",
                        "used_in_fit",
                        "walled_A_m",
                        "walled_sigma2_m2",
                        "walled_sigma2_se_m2",
                        "walled_fit_r2",
                        "used_in_walled_fit",
                        "flux_ratio",
                        "transient_walled_sigma2_m2",
                    ]
                ]
            )
    out = pd.concat(tables.values(), ignore_index=True)
    out["machine"] = f"{platform.machine()} {platform.processor() or ''}".strip()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    out.to_csv(args.out, index=False, float_format="%.6g")
    plot(
        cases,
        tables,
        binned,
        fits,
        args.show if args.show in cases else next(iter(cases)),
        args.out.with_suffix(".png"),
    )
    print(f"wrote {args.out} and {args.out.with_suffix('.png')}")


if __name__ == "__main__":
    main()
