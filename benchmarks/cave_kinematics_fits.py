"""The measurement of ``bench_cave_kinematics.py`` (the Measurement paragraph of its docstring): Δz(r, z)
of the elements binned over a window of the draw, the free Gaussian and the walled kinematic model fitted
at each height, the heights kept for σ² = 2B(z − z0), the fits of B and their spread over sub-windows."""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from cavefrag.cave import imz
from cavefrag.cave.draw_log import read_draw_log
from cavefrag.cave.setup import FRAME_COLUMNS, CaveSetup
from cavefrag.liggghts.dumps import dump_files, read_dump_file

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
    """Δz(r, z) over the frames with months in [start_month, end_month], pooled (the benchmark's
    docstring)."""
    g = case.setup.geometry
    log = read_draw_log(work / "drawn", case.setup.schedule)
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
    """Both profile fits at every height (the benchmark's docstring)."""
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
