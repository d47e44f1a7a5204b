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
Nothing is asserted: this is a measurement.
"""

from __future__ import annotations

import argparse
import copy
import functools
import itertools
import json
import math
import os
import platform
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from cavefrag.cave import imz
from cavefrag.cave.draw_log import read_draw_log
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import FRAME_COLUMNS, CaveSetup
from cavefrag.config import load_config
from cavefrag.liggghts.dumps import dump_files, read_dump_file

HERE = Path(__file__).resolve().parent
COLUMN_HEIGHT_M = 60.0
CASES = ("1.0:40", "1.5:40", "1.5:60", "1.5:60:13.8", "2.0:60")
"""Element radius R (m) : side L of the square walled sector (m). 60 m is the schema's largest drawpoint
spacing; R = 1 m runs in a 40 m sector (a 60 m one holds 27 900 elements, whose settle alone took over
10 minutes on 2 shared cores), and R = 1.5 m in both sizes shows what the sector size does. A third
field sets ``cave.sector.opening_m`` (m): R = 1.5 m with the 13.8 m opening that R = 2 m gets separates
the element size from the opening, which is otherwise 3 largest-element diameters."""
LOW_TOP_M = 30.0
"""The lower-column fit of the walled model uses the heights up to this bin centre (2–18 m above the apex
level), where σ does not depend on the sector size (40 m and 60 m agree)."""
DZ_M = imz.DZ_M
"""Height bins (m): the binning is :func:`cavefrag.cave.imz.eulerian_displacement` (radial bins of
``imz.DR_M``)."""
MIN_BIN_COUNT = 5
"""Radial bins with fewer element-intervals are left out of the profile fits."""
MIN_FIT_R2 = 0.8
"""A height's profile fit must explain at least this fraction of the variance of its bin means."""
WALL_FRACTION = 0.1
"""Free Gaussian: a height is clear of the walls when its fitted Δz at r = L/2 is below this fraction of A."""
BLOCKS = 3
"""Sub-windows for the uncertainty of B."""
SHOW_HEIGHTS_M = (14.0, 22.0, 30.0, 42.0, 58.0)
"""Heights (bin centres) drawn in the left panel."""
IMZ_HEIGHT_M = 30.0
"""Height (bin centre) at which the IMZ widths are compared."""

FITS = {
    "free": ("", "used_in_fit", ""),
    "walled": ("walled_", "used_in_walled_fit", "walled_"),
    "low": ("walled_", "used_in_low_fit", "low_"),
}
"""σ² = 2B(z − z0) fits: name → (σ² column prefix, heights column, output prefix)."""


@dataclass(frozen=True)
class Case:
    radius_m: float
    side_m: float
    opening_m: float | None
    setup: CaveSetup
    cfg: dict

    @property
    def name(self) -> str:
        tail = f"_a{self.opening_m:.1f}" if self.opening_m else ""
        return f"R{self.radius_m:.2f}_L{self.side_m:.0f}{tail}"

    @property
    def label(self) -> str:
        tail = f", a = {self.setup.geometry.opening_m:.1f} m" if self.opening_m else ""
        return f"R = {self.radius_m:g} m, L = {self.side_m:.0f} m{tail}"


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


@functools.cache
def read_frames(work: Path) -> tuple[np.ndarray, list[dict]]:
    """Frame steps and per-frame ids, positions and radii cubed, in step order (read once per run)."""
    steps, frames = [], []
    for path in dump_files(work / "frames" / "frame_*.bin"):
        (frame,) = read_dump_file(path, FRAME_COLUMNS)
        steps.append(frame.step)
        frames.append(
            {
                "id": frame.column("id").astype(np.int64),
                "x": frame.columns_of("x", "y", "z"),
                "r3": frame.column("radius") ** 3,
            }
        )
    return np.asarray(steps), frames


def gaussian(r: np.ndarray, amplitude: float, sigma2: float) -> np.ndarray:
    return amplitude * np.exp(-(r**2) / (2.0 * sigma2))


def binned_displacement(case: Case, work: Path, start_month: float, end_month: float = math.inf) -> dict:
    """Δz(r, z) over the frames with months in [start_month, end_month], pooled (module docstring)."""
    g = case.setup.geometry
    log = read_draw_log(work / "drawn", case.setup.rates_kg_per_month)
    steps, frames = read_frames(work)
    months = log.sector_month_before(steps)
    first = int(np.searchsorted(months, start_month, side="left"))
    last = min(int(np.searchsorted(months, end_month, side="right")), len(frames))
    window = list(range(first, last))
    if len(window) < 2:
        raise ValueError(f"{case.name}: {len(window)} frames in months {start_month}–{end_month}")
    centre = np.array([0.5 * g.length_x_m, 0.5 * g.length_y_m])
    top_layer = g.top_m - 4.0 * case.setup.radius_large_m  # the top-up layer: elements are inserted there
    field = imz.eulerian_displacement(
        [frames[k]["id"] for k in window],
        [frames[k]["x"] for k in window],
        (float(centre[0]), float(centre[1])),
        g.drawbell_depth_m,
        top_layer,
        case.side_m,
    )
    z_edges = field.height_edges_m + g.drawbell_depth_m
    shape = field.count.shape
    begin = frames[window[0]]  # distinct elements and solid fraction per height slab at the window start
    iz0 = np.searchsorted(z_edges, begin["x"][:, 2], side="right") - 1
    distinct = np.array([int(np.sum(iz0 == k)) for k in range(shape[0])])
    solid = np.array([4.0 / 3.0 * math.pi * begin["r3"][iz0 == k].sum() for k in range(shape[0])])
    drawn = log.table[(log.table["step"] >= steps[window[0]]) & (log.table["step"] < steps[window[-1]])]
    return {
        "z_edges": z_edges,
        "r_edges": field.r_edges_m,
        "displacement_m": field.displacement_m,
        "se_m": field.se_m,
        "count": field.count,
        "r_mean": field.r_mean_m,
        "n_intervals": field.n_intervals,
        "distinct": distinct,
        "phi": solid / (g.footprint_m2 * DZ_M),
        "drawn_solid_m3": float(drawn["mass_kg"].sum() / case.setup.density_kg_m3),
        "months": (float(months[window[0]]), float(months[window[-1]])),
        "frames": len(frames),
        "drawn_elements": len(log.table),
        "drawn_kg": log.total_kg,
        "centre": centre,
        "pairs": list(field.positions),
    }


def _weighted_fit(model, n: int, disp: np.ndarray, se: np.ndarray, p0: tuple[float, float]) -> tuple:
    """A, se(A), σ², se(σ²), R² of ``model`` fitted to ``disp`` (bin standard errors, floored at 5 % of
    the largest |Δz|: bins of a few elements have spuriously small spreads)."""
    weights = np.maximum(se, 0.05 * np.abs(disp).max())
    try:
        p, cov = curve_fit(
            model, np.zeros(n), disp, p0=p0, sigma=weights, bounds=([0.0, 1e-2], [np.inf, 1e4]), maxfev=20000
        )
    except RuntimeError:
        return (np.nan,) * 5
    resid = disp - model(None, *p)
    quality = 1.0 - np.sum(resid**2) / np.sum((disp - disp.mean()) ** 2)
    errors = np.sqrt(np.diag(cov))
    return float(p[0]), float(errors[0]), float(p[1]), float(errors[1]), float(quality)


def profile_models(case: Case, binned: dict, k: int) -> dict:
    """The two profile models of height ``k`` as functions of (A, σ²) over their radial bins."""
    count, r_mean = binned["count"][k], binned["r_mean"][k]
    xy, (cx, cy), side = binned["pairs"][k], binned["centre"], case.side_m
    free = (count >= MIN_BIN_COUNT) & (binned["r_edges"][1:] <= 0.5 * side + 1e-9)
    walled = count >= MIN_BIN_COUNT
    ir = xy[:, 2].astype(int)

    def walled_means(amplitude: float, sigma2: float) -> np.ndarray:
        gx, gy = imz.image_sum(xy[:, 0], cx, side, sigma2), imz.image_sum(xy[:, 1], cy, side, sigma2)
        values = amplitude * gx * gy
        return np.bincount(ir, values, minlength=len(count)) / np.maximum(count, 1.0)

    return {
        "free": (free, lambda _, a, s2: gaussian(r_mean[free], a, s2)),
        "walled": (walled, lambda _, a, s2: walled_means(a, s2)[walled]),
        "walled_means": walled_means,
    }


def fit_heights(case: Case, binned: dict) -> pd.DataFrame:
    """Both profile fits at every height (module docstring)."""
    half = 0.5 * case.side_m
    rows = []
    for k in range(len(binned["z_edges"]) - 1):
        z_lo, z_hi = binned["z_edges"][k], binned["z_edges"][k + 1]
        disp, se = binned["displacement_m"][k], binned["se_m"][k]
        row = {
            "case": case.name,
            "radius_m": case.radius_m,
            "diameter_m": 2.0 * case.radius_m,
            "side_m": case.side_m,
            "opening_m": case.setup.geometry.opening_m,
            "z_m": 0.5 * (z_lo + z_hi),
            "z_lo_m": z_lo,
            "z_hi_m": z_hi,
            "n_elements": int(binned["distinct"][k]),
            "n_element_intervals": int(binned["count"][k].sum()),
            "solid_fraction": float(binned["phi"][k]),
        }
        models = profile_models(case, binned, k)
        for name, prefix in (("free", ""), ("walled", "walled_")):
            use, model = models[name]
            fit = (np.nan,) * 5
            if use.sum() >= 4 and disp[use][0] > 0.0:
                fit = _weighted_fit(
                    model, int(use.sum()), disp[use], se[use], (disp[use][0], (0.25 * case.side_m) ** 2)
                )
            a, a_se, s2, s2_se, quality = fit
            row.update(
                {
                    f"{prefix}A_m": a,
                    f"{prefix}A_se_m": a_se,
                    f"{prefix}sigma2_m2": s2,
                    f"{prefix}sigma2_se_m2": s2_se,
                    f"{prefix}sigma_m": math.sqrt(s2) if s2 > 0 else np.nan,
                    f"{prefix}fit_r2": quality,
                }
            )
        s2 = row["sigma2_m2"]
        row["wall_gaussian_fraction"] = math.exp(-(half**2) / (2.0 * s2)) if s2 > 0 else np.nan
        free = models["free"][0]
        row["wall_measured_fraction"] = float(disp[free][-1] / row["A_m"]) if row["A_m"] > 0 else np.nan
        # solid volume through the plane by the walled model over the solid volume drawn (1: no dilation)
        row["flux_ratio"] = (
            row["solid_fraction"]
            * 2.0
            * math.pi
            * row["walled_A_m"]
            * row["walled_sigma2_m2"]
            / (binned["drawn_solid_m3"])
        )
        rows.append(row)
    table = pd.DataFrame(rows)
    table["used_in_fit"], table["used_in_walled_fit"], table["used_in_low_fit"] = select_heights(table)
    return table


def select_heights(table: pd.DataFrame) -> tuple[pd.Series, pd.Series, pd.Series]:
    """Heights of the σ² fits. Both: a good profile fit (R² ≥ MIN_FIT_R2), A at least 3 standard errors
    and σ² within 25 %. Free Gaussian: clear of the walls (fitted Δz at r = L/2 below WALL_FRACTION of
    A). Walled model: σ ≤ L/2 (a wider profile is nearly flat across the sector); its lower-column
    fit only up to LOW_TOP_M."""

    def good(prefix: str) -> pd.Series:
        return (
            (table[f"{prefix}fit_r2"] >= MIN_FIT_R2)
            & (table[f"{prefix}A_m"] >= 3.0 * table[f"{prefix}A_se_m"])
            & (table[f"{prefix}sigma2_se_m2"] <= 0.25 * table[f"{prefix}sigma2_m2"])
        )

    free = good("") & (table["wall_gaussian_fraction"] <= WALL_FRACTION)
    walled = good("walled_") & (table["walled_sigma2_m2"] <= (0.5 * table["side_m"]) ** 2)
    return free, walled, walled & (table["z_m"] <= LOW_TOP_M)


def fit_b(table: pd.DataFrame, prefix: str, used: pd.Series) -> dict:
    """σ² = 2B(z − z0) by least squares over the ``used`` heights, weighted by 1/se(σ²)²."""
    rows = table[used]
    if len(rows) < 3:
        return {"B_m": np.nan, "B_fit_se_m": np.nan, "z0_m": np.nan, "r2": np.nan, "heights": len(rows)}
    z, s2 = rows["z_m"].to_numpy(), rows[f"{prefix}sigma2_m2"].to_numpy()
    w = 1.0 / rows[f"{prefix}sigma2_se_m2"].to_numpy()
    (slope, intercept), cov = np.polyfit(z, s2, 1, w=w, cov=True if len(rows) > 3 else "unscaled")
    mean = np.average(s2, weights=w**2)
    r2 = 1.0 - np.sum(w**2 * (s2 - slope * z - intercept) ** 2) / np.sum(w**2 * (s2 - mean) ** 2)
    return {
        "B_m": slope / 2.0,
        "B_fit_se_m": math.sqrt(cov[0, 0]) / 2.0,
        "z0_m": -intercept / slope,
        "r2": float(r2),
        "heights": len(rows),
    }


def block_b(case: Case, work: Path, start: float, end: float, table: pd.DataFrame) -> dict[str, list]:
    """B of every fit in FITS in BLOCKS consecutive sub-windows, over the whole window's heights."""
    out: dict[str, list] = {name: [] for name in FITS}
    edges = np.linspace(start, end, BLOCKS + 1)
    for lo, hi in itertools.pairwise(edges):
        block = fit_heights(case, binned_displacement(case, work, lo, hi))
        for name, (prefix, heights, _) in FITS.items():
            keep = table[heights].to_numpy() & block[f"{prefix}sigma2_m2"].notna().to_numpy()
            out[name].append(fit_b(block, prefix, pd.Series(keep, index=block.index))["B_m"])
    return out


def imz_width(sigma_m: float) -> float:
    return float(imz.width_from_sigma_m(sigma_m))


def plot(
    cases: dict[str, Case],
    tables: dict[str, pd.DataFrame],
    binned: dict[str, dict],
    fits: dict[str, dict],
    show: str,
    out: Path,
) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(14, 6))
    case, table, data = cases[show], tables[show], binned[show]
    picks = [
        k for k, z in enumerate(table["z_m"]) if z in SHOW_HEIGHTS_M and np.isfinite(table["sigma2_m2"][k])
    ]
    for colour, k in zip(plt.cm.viridis(np.linspace(0.0, 0.85, len(picks))), picks, strict=True):
        row = table.iloc[k]
        count, disp, se, r = data["count"][k], data["displacement_m"][k], data["se_m"][k], data["r_mean"][k]
        ok = count >= MIN_BIN_COUNT
        left.errorbar(
            r[ok],
            disp[ok],
            yerr=se[ok],
            fmt="o",
            ms=3,
            color=colour,
            capsize=2,
            label=f"z = {row.z_m:.0f} m: σ = {row.sigma_m:.1f} m (walled {row.walled_sigma_m:.1f} m)",
        )
        rr = np.linspace(0.0, 0.5 * case.side_m, 100)
        left.plot(rr, gaussian(rr, row.A_m, row.sigma2_m2), color=colour, lw=1.3)
        walled = profile_models(case, data, k)["walled_means"](row.walled_A_m, row.walled_sigma2_m2)
        left.plot(r[ok], walled[ok], color=colour, lw=0.9, ls="--")
    left.axvline(0.5 * case.side_m, color="grey", ls=":", lw=1)
    left.text(
        0.5 * case.side_m, left.get_ylim()[1] * 0.95, " nearest wall", color="grey", fontsize=8, va="top"
    )
    lo, hi = data["months"]
    left.set(
        xlabel="distance from the drawpoint axis r (m)",
        ylabel="downward displacement Δz (m)",
        title=f"{case.label}: Δz over months {lo:.2f}–{hi:.2f}\n"
        "solid: free Gaussian (r ≤ L/2); dashed: walled kinematic model",
    )
    left.legend(fontsize=7.5)
    for colour, (name, tab) in zip(plt.cm.tab10.colors, tables.items(), strict=False):
        c, f = cases[name], fits[name]
        d = 2.0 * c.radius_m
        good = tab[tab["sigma2_m2"].notna()]
        used = good[good["used_in_fit"]]
        right.errorbar(
            used["z_m"], used["sigma2_m2"], yerr=used["sigma2_se_m2"], fmt="o", ms=4, color=colour, capsize=2
        )
        walled = tab[tab["walled_sigma2_m2"].notna()]
        right.plot(walled["z_m"], walled["walled_sigma2_m2"], "x", color=colour, ms=5, alpha=0.8)
        low, whole, free = f["low"], f["walled"], f["free"]
        if np.isfinite(low["B_m"]):
            zz = np.linspace(low["z0_m"], LOW_TOP_M, 20)
            free_text = f"{free['B_m']:.1f}" if np.isfinite(free["B_m"]) else "–"
            right.plot(
                zz,
                2.0 * low["B_m"] * (zz - low["z0_m"]),
                color=colour,
                lw=1.4,
                label=f"{c.label}: B = {low['B_m']:.1f} m = {low['B_m'] / d:.2f} d "
                f"(free {free_text}, whole column {whole['B_m']:.1f} m)",
            )
        if np.isfinite(whole["B_m"]):
            zz = np.linspace(LOW_TOP_M, tab.loc[tab["used_in_walled_fit"], "z_m"].max(), 20)
            right.plot(zz, 2.0 * whole["B_m"] * (zz - whole["z0_m"]), color=colour, lw=0.9, ls="--")
    right.set(
        xlabel="height above the opening z (m)",
        ylabel="σ² (m²)",
        ylim=(0, None),
        xlim=(0, None),
        title="σ² of the free Gaussian (●, clear of the walls) and walled model (×)\n"
        "lines: σ² = 2B(z − z0), walled; solid z ≤ 30 m, dashed whole column",
    )
    right.legend(fontsize=7, title="B of the walled model, z ≤ 30 m", title_fontsize=7.5)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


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
