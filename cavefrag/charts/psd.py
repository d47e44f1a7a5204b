"""PSD charts of the cave and the hybrid method (paper Figs. 6 and 7) with their bands.

The style of every chart in :mod:`cavefrag.charts`: matplotlib Agg, one function per figure, units on
every axis. The code is SI inside; PSD charts show sizes in mm (converted here) on a log axis and cumulative
passing in % (given here as fractions 0–1). Every function writes a PNG at ``path`` (creating the
parent folder), closes its figure, returns the path and raises ``ValueError`` naming the offending
argument on bad input (mismatched lengths, empty data, non-finite values).
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from cavefrag.charts.common import MM_PER_M
from cavefrag.charts.common import save_png as _save
from cavefrag.charts.common import text_label as _label
from cavefrag.charts.common import vector as _vector
from cavefrag.studies.cave_to_mill import MillChain

PSD_FIGSIZE = (8.0, 5.5)
"""Inches; with :data:`DPI` a PSD chart is 1200 × 825 pixels."""
TITLE_CHARACTERS = 80
"""Longest line of a PSD chart's title (it is wrapped to fit the 8-inch figure)."""
PASSING_TOLERANCE = 1e-6
"""How far a passing fraction may stray outside [0, 1] (rounding of a cumulative sum)."""

__all__ = [
    "Bands",
    "cave_to_mill_chart",
    "cave_to_mill_dem_chart",
    "drawpoint_vs_time_chart",
]


# -- checks -------------------------------------------------------------------------------------------


def _sizes(name: str, sizes_m: ArrayLike, *, decreasing: bool) -> NDArray[np.float64]:
    """Sieve sizes (m): finite, > 0, and strictly decreasing when ``decreasing``."""
    sizes = _vector(name, sizes_m)
    if np.any(sizes <= 0.0):
        raise ValueError(f"{name} must be > 0 m, got minimum {float(sizes.min())!r}")
    if decreasing and np.any(np.diff(sizes) >= 0.0):
        raise ValueError(f"{name} must be strictly decreasing (upper size of each class)")
    return sizes


def _passing(name: str, passing: ArrayLike, length: int) -> NDArray[np.float64]:
    """Cumulative passing fractions (0–1), one per size."""
    values = _vector(name, passing, length)
    if np.any(values < -PASSING_TOLERANCE) or np.any(values > 1.0 + PASSING_TOLERANCE):
        raise ValueError(
            f"{name} must be fractions in [0, 1], "
            f"got range [{float(values.min())!r}, {float(values.max())!r}]"
        )
    return np.clip(values, 0.0, 1.0)


def _curves(
    name: str, curves: Sequence[tuple[str, ArrayLike]], length: int, *, allow_empty: bool
) -> list[tuple[str, NDArray[np.float64]]]:
    """``(label, passing)`` pairs checked one by one (the error names ``name[k]``)."""
    items = list(curves)
    if not items and not allow_empty:
        raise ValueError(f"{name} is empty: give at least one (label, passing) pair")
    out = []
    for k, item in enumerate(items):
        if len(item) != 2:
            raise ValueError(f"{name}[{k}] must be a (label, passing) pair, got {len(item)} items")
        label, values = item
        out.append((_label(f"{name}[{k}] label", label), _passing(f"{name}[{k}] ({label})", values, length)))
    return out


def _psd_axes(title: str) -> tuple[Figure, Any]:
    fig, ax = plt.subplots(figsize=PSD_FIGSIZE, constrained_layout=True)
    ax.set_xscale("log")
    ax.set_xlabel("size (mm)")
    ax.set_ylabel("cumulative passing (%)")
    ax.set_ylim(0.0, 100.0)
    ax.grid(True, which="both", alpha=0.3)
    if title:  # wrapped: a mine's description can be longer than the axes are wide
        ax.set_title("\n".join(textwrap.wrap(title, TITLE_CHARACTERS)))
    return fig, ax


# -- uncertainty bands ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Bands:
    """Shaded bands under PSD curves: one ``(low, high)`` passing pair (fractions 0–1, at the chart's
    sizes) or None per curve, and the legend text of the shading (e.g. "P5–P95 of 2048 samples")."""

    pairs: Sequence[tuple[ArrayLike, ArrayLike] | None]
    label: str


def _bands(bands: Bands | None, count: int, length: int) -> list[tuple[NDArray, NDArray] | None]:
    if bands is None:
        return [None] * count
    pairs = list(bands.pairs)
    if len(pairs) != count:
        raise ValueError(f"bands has {len(pairs)} pairs for {count} curves")
    _label("bands label", bands.label)
    out: list[tuple[NDArray, NDArray] | None] = []
    for k, pair in enumerate(pairs):
        if pair is None:
            out.append(None)
            continue
        low, high = (
            _passing(f"bands[{k}] {end}", v, length) for end, v in zip(("low", "high"), pair, strict=True)
        )
        if np.any(low > high + PASSING_TOLERANCE):
            raise ValueError(f"bands[{k}]: the low passing exceeds the high one")
        out.append((low, high))
    return out


def _shade(
    ax: Any, size_mm: NDArray, pairs: Sequence[Any], colours: Sequence[Any], bands: Bands | None
) -> None:
    """The bands, under the curves (which are drawn after, on top); one legend entry for them all."""
    labelled = False
    for pair, colour in zip(pairs, colours, strict=True):
        if pair is None:
            continue
        label = None if labelled else bands.label
        ax.fill_between(
            size_mm, 100.0 * pair[0], 100.0 * pair[1], color=colour, alpha=0.22, lw=0, label=label
        )
        labelled = True


# -- Fig. 6: drawpoint PSDs over time ----------------------------------------------------------------


def drawpoint_vs_time_chart(
    sizes_m: ArrayLike,
    primary_passing: ArrayLike,
    windows: Sequence[tuple[str, ArrayLike]],
    path: str | Path,
    *,
    measured: Sequence[tuple[str, ArrayLike, ArrayLike]] = (),
    contrast: Sequence[tuple[str, ArrayLike]] = (),
    bands: Bands | None = None,
    primary_band: tuple[ArrayLike, ArrayLike] | None = None,
    title: str = "",
) -> Path:
    """Paper Fig. 6: drawpoint PSDs per draw window against the primary PSD and measured sieving.

    ``sizes_m`` are the sieve sizes (upper size of each class, m, strictly decreasing) at which
    ``primary_passing`` and every passing array of ``windows`` (``(label, passing)``, e.g.
    ``("drawpoint 0–6 mo", arr)``) and ``contrast`` are given, as fractions 0–1. The primary is drawn
    in black, each window in its own colour, each ``contrast`` curve (e.g. ξ = 100 %) dashed, in
    the colour of the window at the same position when there are as many as windows (grey
    otherwise). ``measured`` = ``(label, sizes_m, passing)`` triples at their own sieve sizes,
    plotted as markers, coloured like the window at the same position when the counts match.
    ``bands``: one (P5, P95) passing pair per window, shaded in the window's colour under its curve;
    ``primary_band`` the primary's (grey), with them.
    """
    sizes = _sizes("sizes_m", sizes_m, decreasing=True)
    primary = _passing("primary_passing", primary_passing, sizes.size)
    window_curves = _curves("windows", windows, sizes.size, allow_empty=False)
    band_pairs = _bands(bands, len(window_curves), sizes.size)
    if primary_band is not None and bands is None:
        raise ValueError("primary_band needs bands (their legend text)")
    primary_pair = _bands(
        Bands([primary_band], "primary") if primary_band is not None else None, 1, sizes.size
    )
    contrast_curves = _curves("contrast", contrast, sizes.size, allow_empty=True)
    measured_sets = []
    for k, item in enumerate(measured):
        if len(item) != 3:
            raise ValueError(
                f"measured[{k}] must be a (label, sizes_m, passing) triple, got {len(item)} items"
            )
        label, m_sizes, m_passing = item
        label = _label(f"measured[{k}] label", label)
        m_sizes = _sizes(f"measured[{k}] ({label}) sizes_m", m_sizes, decreasing=False)
        m_passing = _passing(f"measured[{k}] ({label}) passing", m_passing, m_sizes.size)
        order = np.argsort(-m_sizes, kind="stable")
        measured_sets.append((label, m_sizes[order], m_passing[order]))

    colours = [f"C{k % 10}" for k in range(len(window_curves))]
    size_mm = sizes * MM_PER_M
    fig, ax = _psd_axes(title or "Drawpoint PSD against time drawn")
    _shade(ax, size_mm, [*band_pairs, *primary_pair], [*colours, "grey"], bands)
    ax.plot(size_mm, 100.0 * primary, color="black", lw=2, label="primary")
    for (label, values), colour in zip(window_curves, colours, strict=True):
        ax.plot(size_mm, 100.0 * values, color=colour, lw=1.8, label=label)
    paired_contrast = len(contrast_curves) == len(window_curves)
    greys = plt.cm.Greys(np.linspace(0.45, 0.8, max(len(contrast_curves), 1)))
    for k, (label, values) in enumerate(contrast_curves):
        colour = colours[k] if paired_contrast else greys[k]
        ax.plot(size_mm, 100.0 * values, color=colour, ls="--", lw=1.2, label=label)
    paired_measured = len(measured_sets) == len(window_curves)
    markers = "osD^vP*X"
    for k, (label, m_sizes, m_passing) in enumerate(measured_sets):
        colour = colours[k] if paired_measured else f"C{(len(window_curves) + k) % 10}"
        ax.plot(
            m_sizes * MM_PER_M,
            100.0 * m_passing,
            ls="none",
            marker=markers[k % len(markers)],
            ms=6,
            mfc="none",
            mew=1.5,
            color=colour,
            label=label,
        )
    ax.legend(loc="upper left", fontsize="small")
    return _save(fig, path)


# -- Fig. 7: cave to mill ------------------------------------------------------------------------------


def cave_to_mill_dem_chart(
    sizes_m: ArrayLike,
    stages: Sequence[tuple[str, ArrayLike]],
    path: str | Path,
    *,
    measured_sag_feed: tuple[ArrayLike, ArrayLike] | None = None,
    bands: Bands | None = None,
    title: str = "",
) -> Path:
    """Paper Fig. 7: primary → drawpoint → crusher → stockpile → SAG feed, with the measured SAG feed.

    ``stages`` = ``(label, passing)`` in chain order, passing (fractions 0–1) at ``sizes_m`` (upper
    size of each class, m, strictly decreasing); coloured along the chain by a colour map.
    ``measured_sag_feed`` = ``(sizes_m, passing)`` at its own sieve sizes, drawn as a dotted black
    line with markers labelled "measured SAG feed". ``bands``: a (P5, P95) passing pair or None per
    stage, shaded in the stage's colour under its curve.
    """
    sizes = _sizes("sizes_m", sizes_m, decreasing=True)
    stage_curves = _curves("stages", stages, sizes.size, allow_empty=False)
    band_pairs = _bands(bands, len(stage_curves), sizes.size)
    measured = None
    if measured_sag_feed is not None:
        if len(measured_sag_feed) != 2:
            raise ValueError(
                f"measured_sag_feed must be a (sizes_m, passing) pair, got {len(measured_sag_feed)} items"
            )
        m_sizes = _sizes("measured_sag_feed sizes_m", measured_sag_feed[0], decreasing=False)
        m_passing = _passing("measured_sag_feed passing", measured_sag_feed[1], m_sizes.size)
        order = np.argsort(-m_sizes, kind="stable")
        measured = (m_sizes[order], m_passing[order])

    fig, ax = _psd_axes(f"Cave to mill: {title}" if title else "Cave to mill")
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(stage_curves)))
    _shade(ax, sizes * MM_PER_M, band_pairs, colours, bands)
    for (label, values), colour in zip(stage_curves, colours, strict=True):
        ax.plot(sizes * MM_PER_M, 100.0 * values, marker=".", ms=3, color=colour, label=label)
    if measured is not None:
        ax.plot(
            measured[0] * MM_PER_M,
            100.0 * measured[1],
            color="black",
            ls=":",
            lw=1.5,
            marker="o",
            ms=4,
            label="measured SAG feed",
        )
    ax.legend(title="stage", loc="upper left", fontsize="small")
    return _save(fig, path)


def cave_to_mill_chart(chain: MillChain, path: str | Path) -> Path:
    """:func:`cave_to_mill_dem_chart` of the cave-to-mill job's chain
    (:func:`cavefrag.studies.cave_to_mill.cave_to_mill`), with its bands where it has them."""
    bands = Bands(chain.band_pairs, chain.band_label) if chain.band_pairs is not None else None
    return cave_to_mill_dem_chart(
        chain.sizes_m,
        chain.curves,
        path,
        measured_sag_feed=chain.measured_sag_feed,
        bands=bands,
        title=chain.title,
    )


# -- ξ back-analysis --------------------------------------------------------------------------------------
