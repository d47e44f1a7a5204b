"""The isolated-draw calibration of a mine's cave DEM: one drawpoint in a walled square sector, drawn for a
fixed mass, and the IMZ width it shows (:mod:`cavefrag.cave.imz`).

Every run of a mine's cave DEM gets one (keyed like the other DEM runs): the mine's elements, contact
law, drawbell and event speed, in a sector of side :data:`SIDE_M` with a :data:`COLUMN_M` column, settled
for :data:`SETTLE_S` and drawn :data:`DRAWN_MONTHS` at :data:`DRAW_RATE_T_PER_DAY` (18.3 kt), frames at
every event, energy frames only at the events. The first :data:`TRANSIENT_FRACTION` of the draw is left
out of the measurement.
"""

from __future__ import annotations

import copy
import itertools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from cavefrag.cave import imz
from cavefrag.cave.draw_log import read_draw_log
from cavefrag.cave.elements import read_frame
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.liggghts.dumps import dump_files

SIDE_M = 40.0
"""Side of the walled square sector (m): σ ≤ L/2 = 20 m over the fitted heights at R = 1–1.5 m."""
COLUMN_M = 60.0
"""Caved column above the apex (m): the fitted heights reach 18 m above it."""
DRAW_RATE_T_PER_DAY = 300.0
DRAWN_MONTHS = 2.0
"""The mass drawn: 2 months at 300 t/day (18.3 kt), the same for every mine."""
SETTLE_S = 30.0
"""DEM settle time of the calibration (s): enough for its 60 m column to come to rest (the CI sector's)."""
TRANSIENT_FRACTION = 0.125
"""The first 1/8 of the draw (0.25 months) is left out: the movement zone is still growing."""


def isolated_draw_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of the validated ``cfg`` whose cave sector is the isolated-draw calibration (module docstring):
    the mine's elements, contacts, drawbell and event speed; everything else of the sector fixed."""
    out = copy.deepcopy(dict(cfg))
    sector = out["cave"]["sector"]
    sector.update(
        drawpoints_x=1,
        drawpoints_y=1,
        spacing_x_m=SIDE_M,
        spacing_y_m=SIDE_M,
        column_height_m=COLUMN_M,
        boundary="walls",
    )
    out["cave"]["dem"]["settle_s"] = SETTLE_S
    draw = out["cave"]["draw"]
    draw.update(
        rate_factors=None,
        schedule_csv=None,
        sample_every_events=1,
        energy_every_steps=draw["event_steps"],
        warm_up_columns=0.0,
    )
    out["mine"].update(draw_rate_t_per_day=DRAW_RATE_T_PER_DAY, report_months=[DRAWN_MONTHS])
    return out


def isolated_draw_params(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """``{"settle": …, "draw": …}``: what the calibration's settle and draw read (their key)."""
    iso = isolated_draw_config(cfg)
    return {"settle": settle_params(iso), "draw": draw_params(iso)}


def read_frames(workdir: Path, setup: CaveSetup) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """Months (sector clock before each frame), ids and positions of the draw's frames, in time order."""
    paths = dump_files(workdir / "frames" / "frame_*.bin")
    frames = [read_frame(p) for p in paths]
    steps = np.array([f.step for f in frames], dtype=np.int64)
    months = read_draw_log(workdir / "drawn", setup.schedule).sector_month_before(steps)
    ids = [f.column("id").astype(np.int64) for f in frames]
    positions = [f.columns_of("x", "y", "z") for f in frames]
    return months, ids, positions


def measure(setup: CaveSetup, months: np.ndarray, ids: list, positions: list) -> dict[str, Any]:
    """B, H0 and the per-height profiles of the calibration's frames after the transient (SI).

    Returns ``b_m``, ``b_block_se_m`` (spread over :data:`imz.BLOCKS` sub-windows), ``b_fit_se_m``, ``h0_m``,
    ``r2``, ``heights_fitted`` and ``profiles`` (a row per height: H, σ², its se, R², used).
    """
    g = setup.geometry
    centre = (0.5 * g.length_x_m, 0.5 * g.length_y_m)
    top = g.top_m - 4.0 * setup.radius_large_m  # below the top-up layer
    start = TRANSIENT_FRACTION * setup.draw_months
    first = int(np.searchsorted(months, start, side="left"))

    def window(lo: int, hi: int) -> tuple[imz.DisplacementField, list[imz.ProfileFit]]:
        field = imz.eulerian_displacement(
            ids[lo:hi], positions[lo:hi], centre, g.drawbell_depth_m, top, g.length_x_m
        )
        return field, imz.fit_walled_profiles(field, centre, g.length_x_m)

    if len(months) - first < 2 * imz.BLOCKS:
        raise ValueError(f"{len(months) - first} frames after the transient: too few to measure the IMZ")
    field, fits = window(first, len(months))
    heights = field.heights_m
    used = imz.low_column_heights(fits, heights, g.length_x_m)
    line = imz.diffusion_fit_of(fits, heights, used)
    blocks = []
    edges = np.linspace(first, len(months) - 1, imz.BLOCKS + 1).round().astype(int)
    for lo, hi in itertools.pairwise(edges):  # sub-windows sharing their boundary frames
        _, block_fits = window(int(lo), int(hi) + 1)
        keep = used & np.array([np.isfinite(f.sigma2_m2) for f in block_fits])
        blocks.append(imz.diffusion_fit_of(block_fits, heights, keep).b_m)
    spread = np.asarray(blocks, dtype=float)
    n_ok = int(np.isfinite(spread).sum())
    return {
        "b_m": line.b_m,
        "b_fit_se_m": line.b_fit_se_m,
        "b_block_se_m": float(np.nanstd(spread, ddof=1) / math.sqrt(n_ok)) if n_ok > 1 else math.nan,
        "b_blocks_m": spread.tolist(),
        "h0_m": line.h0_m,
        "r2": line.r2,
        "heights_fitted": line.heights,
        "window_months": [float(months[first]), float(months[-1])],
        "intervals": field.n_intervals,
        "profiles": [
            {
                "height_m": float(h),
                "sigma2_m2": f.sigma2_m2,
                "sigma2_se_m2": f.sigma2_se_m2,
                "fit_r2": f.r2,
                "used": bool(u),
            }
            for h, f, u in zip(heights, fits, used, strict=True)
        ],
    }
