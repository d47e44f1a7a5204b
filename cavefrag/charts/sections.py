"""Vertical sections of the cave sector: every element a circle of its true radius, coloured by a value
or by its flow zone (plug flow, shearing, stagnant)."""

from __future__ import annotations

import logging
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm, Normalize
from numpy.typing import ArrayLike

from cavefrag.cave.draw_jobs import Snapshot
from cavefrag.cave.sections import floor_section, section_rows
from cavefrag.cave.zones import ZONES
from cavefrag.charts.common import save_png, text_label, vector

SECTION_FIGSIZE = (8.0, 6.0)
ZONE_COLOURS = {"plug": "#4c72b0", "shearing": "#dd8452", "stagnant": "#8c8c8c"}
"""Colours of the flow zones (:data:`cavefrag.cave.zones.ZONES`)."""


def section_figsize(
    x: np.ndarray, z: np.ndarray, radius: np.ndarray, outline: np.ndarray | None
) -> tuple[float, float]:
    """Figure size for a section of this aspect (a tall narrow sector gets a narrow figure):
    :data:`SECTION_FIGSIZE` for a section 4 : 3 wide, narrower down to 5 in for a tall one."""
    width = float(np.ptp(np.concatenate([x - radius, x + radius])))
    height = float(np.ptp(np.concatenate([z - radius, z + radius])))
    if outline is not None:
        width = max(width, float(np.ptp(outline[:, 0])))
    aspect = width / max(height, 1e-300)
    return (float(np.clip(3.0 + 6.0 * aspect, 5.0, SECTION_FIGSIZE[0])), SECTION_FIGSIZE[1] * 1.5)


def sector_section_chart(
    x_m: ArrayLike,
    z_m: ArrayLike,
    radius_m: ArrayLike,
    values: ArrayLike,
    path: str | Path,
    *,
    label: str,
    unit: str,
    log: bool = False,
    outline: ArrayLike | None = None,
    title: str = "",
    categories: Sequence[str] | None = None,
) -> Path:
    """A vertical section of the sector: each element a circle of its true radius coloured by ``values``.

    The caller selects the elements in a slab; ``x_m``, ``z_m`` (m) are their centres in the section
    plane and ``radius_m`` their radii, all of the same length as ``values``. The colour bar reads
    ``f"{label} ({unit})"``; with ``log`` a logarithmic scale, values ≤ 0 shown at the smallest
    positive value. ``outline`` is an optional (n, 2) polyline (x, z in m) of the drawbell floor,
    drawn in grey. With ``categories`` the values are codes 0 … n − 1 of those names (e.g. the flow zones),
    coloured by :data:`ZONE_COLOURS` where a name is one, with a legend-like colour bar of the names.
    """
    x = vector("x_m", x_m)
    z = vector("z_m", z_m, x.size)
    radius = vector("radius_m", radius_m, x.size)
    if np.any(radius <= 0.0):
        raise ValueError(f"radius_m must be > 0 m, got minimum {float(radius.min())!r}")
    data = vector("values", values, x.size)
    label = text_label("label", label)
    if not isinstance(unit, str):
        raise ValueError(f"unit must be a string, got {unit!r}")
    line = None
    if outline is not None:
        line = np.asarray(outline, dtype=float)
        if line.ndim != 2 or line.shape[1] != 2 or line.shape[0] < 2:
            raise ValueError(f"outline must be an (n, 2) array of (x, z) with n ≥ 2, got shape {line.shape}")
        if not np.all(np.isfinite(line)):
            raise ValueError("outline contains non-finite values (NaN or inf)")

    norm: Normalize
    cmap: str | ListedColormap = "viridis"
    if categories is not None:
        names = [text_label(f"categories[{k}]", c) for k, c in enumerate(categories)]
        if log or np.any(data != np.round(data)) or data.min() < 0 or data.max() > len(names) - 1:
            raise ValueError(f"categorical values must be codes 0–{len(names) - 1} (and log=False)")
        palette = plt.get_cmap("tab10")
        cmap = ListedColormap([ZONE_COLOURS.get(n, palette(k)) for k, n in enumerate(names)])
        norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    elif log:
        positive = data[data > 0.0]
        if positive.size == 0:
            raise ValueError(f"values has no positive value, so log=True cannot colour it ({label})")
        smallest = float(positive.min())
        data = np.maximum(data, smallest)
        norm = LogNorm(vmin=smallest, vmax=max(float(data.max()), smallest * (1.0 + 1e-12)))
    else:
        norm = Normalize(vmin=float(data.min()), vmax=float(data.max()))

    fig, ax = plt.subplots(figsize=section_figsize(x, z, radius, line), constrained_layout=True)
    circles = EllipseCollection(
        2.0 * radius,
        2.0 * radius,
        np.zeros_like(radius),
        units="xy",
        offsets=np.column_stack([x, z]),
        offset_transform=ax.transData,
        cmap=cmap,
        norm=norm,
        edgecolors="none",
    )
    circles.set_array(data)
    ax.add_collection(circles)
    x_lo, x_hi = float(np.min(x - radius)), float(np.max(x + radius))
    z_lo, z_hi = float(np.min(z - radius)), float(np.max(z + radius))
    if line is not None:
        ax.plot(line[:, 0], line[:, 1], color="grey", lw=2, label="drawbell floor")
        x_lo, x_hi = min(x_lo, float(line[:, 0].min())), max(x_hi, float(line[:, 0].max()))
        z_lo, z_hi = min(z_lo, float(line[:, 1].min())), max(z_hi, float(line[:, 1].max()))
        ax.legend(loc="upper right", fontsize="small")
    pad = 0.02 * max(x_hi - x_lo, z_hi - z_lo)
    ax.set_xlim(x_lo - pad, x_hi + pad)
    ax.set_ylim(z_lo - pad, z_hi + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(textwrap.fill(title or f"Section: {label}", 70), fontsize="small")
    shrink = 0.9 if categories is None else 0.4  # a few names need no tall bar
    bar = fig.colorbar(circles, ax=ax, label=f"{label} ({unit})" if unit else label, shrink=shrink)
    if categories is not None:
        bar.set_ticks(np.arange(len(categories)), labels=list(categories))
    return save_png(fig, path)


def zone_shares(codes: ArrayLike) -> str:
    """The share of each flow zone (:data:`cavefrag.cave.zones.ZONES`) among zone ``codes``, e.g.
    ``"plug 40%, shearing 35%, stagnant 25%"``."""
    codes = np.asarray(codes)
    return ", ".join(f"{name} {np.mean(codes == k):.0%}" for k, name in enumerate(ZONES))


def section_charts(
    last: Snapshot,
    zoned: Snapshot,
    geometry: Mapping[str, Any],
    description: str,
    *,
    strain: str | Path,
    stress: str | Path,
    zones: str | Path,
    log: logging.Logger,
) -> None:
    """Rule ``cave_sections``, its charts: the section through the drawpoints (:func:`cavefrag.cave.
    sections.section_rows` of ``geometry``, the setup's ``section_geometry()``) of the ``last`` sample's
    accumulated shear strain and max octahedral stress, and of the ``zoned`` sample's flow zones
    (:func:`cavefrag.cave.draw_jobs.section_snapshots`), at ``strain``, ``stress`` and ``zones``;
    ``description`` opens the titles. Logs the zones' shares and the elements shown."""
    positions, radius = last.positions_m, last.radius_m
    slab = section_rows(positions, geometry)
    outline = floor_section(geometry)
    title = f"{description}: section through the drawpoints after {last.month:.3g} months"
    sector_section_chart(
        positions[slab, 0],
        positions[slab, 2],
        radius[slab],
        last.values["shear_strain"][slab],
        strain,
        label="accumulated shear strain Γ",
        unit="-",
        log=True,
        outline=outline,
        title=title,
    )
    sector_section_chart(
        positions[slab, 0],
        positions[slab, 2],
        radius[slab],
        last.values["max_octahedral_stress_pa"][slab] / 1e6,
        stress,
        label="max octahedral stress σ_oct",
        unit="MPa",
        outline=outline,
        title=title,
    )
    zone_slab = section_rows(zoned.positions_m, geometry) & (zoned.values["zone"] >= 0)
    codes = zoned.values["zone"][zone_slab]
    shares = zone_shares(codes)
    sector_section_chart(
        zoned.positions_m[zone_slab, 0],
        zoned.positions_m[zone_slab, 2],
        zoned.radius_m[zone_slab],
        codes.astype(float),
        zones,
        label="flow zone over the last strain interval",
        unit="",
        outline=outline,
        title=f"{description}: flow zones up to month {zoned.month:.3g} ({shares})",
        categories=ZONES,
    )
    log.info("flow zones in the section up to month %.3g: %s", zoned.month, shares)
    log.info(
        "sections of %d elements at month %.3g; VTU of %d elements", int(slab.sum()), last.month, len(radius)
    )
