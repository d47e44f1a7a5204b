"""Size classes and particle-size distributions (PSDs).

Conventions (docs/design.md §8), SI inside (sizes in metres):

* A :class:`SizeGrid` is a descending list of class *upper* boundaries ``upper_m`` (sieve apertures).
  Class ``i`` holds material passing ``upper_m[i]`` and retained on ``upper_m[i + 1]``; the last class
  is the pan (passing the smallest sieve, lower boundary 0).
* A PSD is the mass fraction *retained* per class, shape ``(..., n)``, non-negative, summing to 1.
  Leading axes are independent material elements.
* Cumulative passing ``passing[..., i]`` is the fraction finer than ``upper_m[i]`` (so ``passing[0]``
  is 1): this is the ``size_m, retained, passing`` table written to CSV.
* Between sieves, cumulative passing is interpolated linearly in log(size) (the usual sieve-chart
  convention); inside the pan it is interpolated linearly in size down to 0 passing at size 0.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.core import checks

SQRT2 = float(np.sqrt(2.0))
PSD_SUM_TOLERANCE = 1e-9


@dataclass(frozen=True)
class SizeGrid:
    """Descending class upper boundaries (m). Class ``i`` spans ``[lower_m[i], upper_m[i])``."""

    upper_m: NDArray[np.float64]

    def __post_init__(self) -> None:
        upper = np.asarray(self.upper_m, dtype=float)
        if upper.ndim != 1 or upper.size < 2:
            raise ValueError(f"size grid needs at least 2 sieve sizes, got {upper.size}")
        if not np.all(np.isfinite(upper)) or np.any(upper <= 0.0):
            raise ValueError(f"sieve sizes must be finite and > 0 m, got {upper.tolist()}")
        if np.any(np.diff(upper) >= 0.0):
            raise ValueError("sieve sizes must be strictly descending")
        upper.setflags(write=False)
        object.__setattr__(self, "upper_m", upper)

    @property
    def n(self) -> int:
        """Number of size classes (including the pan)."""
        return int(self.upper_m.size)

    @property
    def lower_m(self) -> NDArray[np.float64]:
        """Lower class boundaries (m); the pan's lower boundary is 0."""
        return np.append(self.upper_m[1:], 0.0)

    @property
    def representative_m(self) -> NDArray[np.float64]:
        """Geometric-mean size of each class (m); the pan uses the same ratio below its top sieve."""
        up = self.upper_m
        rep = np.sqrt(up[:-1] * up[1:])
        pan = up[-1] / np.sqrt(up[-2] / up[-1])
        return np.append(rep, pan)


def sieve_series(top_m: float, bottom_m: float, ratio: float = SQRT2) -> SizeGrid:
    """Geometric sieve series ``top_m, top_m/ratio, …`` down to the first sieve ≤ ``bottom_m``.

    ``top_m`` must exceed the largest fragment; everything passing the last sieve is the pan.
    """
    checks.positive("top_m", top_m)
    checks.positive("bottom_m", bottom_m)
    checks.number("ratio", ratio, low=1.0, low_open=True)
    if bottom_m >= top_m:
        raise ValueError(f"bottom_m ({bottom_m!r}) must be smaller than top_m ({top_m!r})")
    n_steps = int(np.ceil(np.log(top_m / bottom_m) / np.log(ratio) - 1e-9))
    return SizeGrid(top_m / ratio ** np.arange(n_steps + 1))


def check_psd(retained: ArrayLike, name: str = "psd") -> NDArray[np.float64]:
    """Return ``retained`` as a float array after checking it is a PSD; raise ``ValueError`` otherwise."""
    psd = np.asarray(retained, dtype=float)
    if psd.ndim == 0:
        raise ValueError(f"{name} must be an array of mass fractions, got a scalar")
    if not np.all(np.isfinite(psd)):
        raise ValueError(f"{name} contains non-finite values")
    if np.any(psd < 0.0):
        worst = float(psd.min())
        raise ValueError(f"{name} has a negative mass fraction ({worst!r})")
    total = psd.sum(axis=-1)
    bad = np.abs(total - 1.0) > PSD_SUM_TOLERANCE
    if np.any(bad):
        raise ValueError(
            f"{name} mass fractions must sum to 1, got {float(np.ravel(total)[np.argmax(np.ravel(bad))])!r}"
        )
    return psd


def passing(retained: ArrayLike) -> NDArray[np.float64]:
    """Cumulative fraction passing each class's upper boundary (reverse cumulative sum)."""
    psd = np.asarray(retained, dtype=float)
    return np.flip(np.cumsum(np.flip(psd, axis=-1), axis=-1), axis=-1)


def retained_from_passing(cumulative_passing: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`passing`: retained fractions from passing at each upper boundary."""
    cum = np.asarray(cumulative_passing, dtype=float)
    return cum - np.append(cum[..., 1:], np.zeros((*cum.shape[:-1], 1)), axis=-1)


def passing_at(grid: SizeGrid, retained: ArrayLike, size_m: ArrayLike) -> NDArray[np.float64]:
    """Fraction finer than ``size_m`` for a single PSD, interpolated as described in the module doc.

    ``retained`` must be a PSD (:func:`check_psd`): a zero-mass, unnormalised or NaN row (a drawpoint
    that drew nothing) is refused, not read as a curve."""
    return passing_at_size(grid, _single_psd(grid, retained, "passing_at"), size_m)


def passing_at_size(grid: SizeGrid, retained: ArrayLike, size_m: ArrayLike) -> NDArray[np.float64]:
    """Fraction finer than ``size_m`` of every PSD of ``retained`` (..., n), as :func:`passing_at`
    (the PSDs are not checked here); a scalar size gives shape (...)."""
    size = np.asarray(size_m, dtype=float)
    cum = passing(retained)
    log_up = np.log(grid.upper_m[::-1])
    if cum.ndim == 1:
        inside = np.interp(np.log(np.maximum(size, grid.upper_m[-1])), log_up, cum[::-1])
    else:
        if size.ndim:
            raise ValueError("passing_at_size takes one size for a batch of PSDs")
        x = float(np.log(max(float(size), grid.upper_m[-1])))
        k = int(np.clip(np.searchsorted(log_up, x, side="right") - 1, 0, grid.n - 2))
        reversed_cum = cum[..., ::-1]
        t = (x - log_up[k]) / (log_up[k + 1] - log_up[k])
        inside = reversed_cum[..., k] + t * (reversed_cum[..., k + 1] - reversed_cum[..., k])
        inside = np.where(x >= log_up[-1], reversed_cum[..., -1], inside)
    pan = cum[..., -1] * np.clip(size / grid.upper_m[-1], 0.0, 1.0)
    return np.where(size >= grid.upper_m[-1], np.where(size >= grid.upper_m[0], 1.0, inside), pan)


def size_at_passing(grid: SizeGrid, retained: ArrayLike, fraction: float) -> float:
    """Size (m) at which ``fraction`` of the mass passes (P80 for 0.8), log-interpolated between sieves.

    ``retained`` must be a PSD (:func:`check_psd`); empty classes are fine (all mass in one class
    interpolates inside that class), a zero-mass or unnormalised stream is refused."""
    return float(sizes_at_passing(grid, _single_psd(grid, retained, "size_at_passing"), fraction))


def sizes_at_passing(grid: SizeGrid, retained: ArrayLike, fraction: float) -> NDArray[np.float64]:
    """:func:`size_at_passing` of every PSD of ``retained`` (..., n) → (...) (m); not checked here."""
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"passing fraction must be in (0, 1), got {fraction!r}")
    cum = passing(retained)
    pan = cum[..., -1]
    # cum is non-increasing with index: the first sieve whose passing is below the fraction (≥ 1 when
    # the fraction is above the pan's passing; cum[0] = 1)
    i = np.maximum(np.argmax(cum < fraction, axis=-1), 1)
    hi = np.take_along_axis(cum, (i - 1)[..., None], axis=-1)[..., 0]
    lo = np.take_along_axis(cum, i[..., None], axis=-1)[..., 0]
    x_hi, x_lo = grid.upper_m[i - 1], grid.upper_m[i]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # used only where finite
        t = (fraction - lo) / (hi - lo)
        between = np.exp(np.log(x_lo) + t * (np.log(x_hi) - np.log(x_lo)))
        in_pan = grid.upper_m[-1] * fraction / pan
    return np.where(fraction <= pan, in_pan, np.where(hi == lo, x_lo, between))


def _single_psd(grid: SizeGrid, retained: ArrayLike, caller: str) -> NDArray[np.float64]:
    psd = np.asarray(retained, dtype=float)
    if psd.ndim != 1:
        raise ValueError(f"{caller} takes a single PSD (1-D)")
    if psd.shape != (grid.n,):
        raise ValueError(f"{caller}: the PSD has {psd.size} classes, the grid {grid.n}")
    return check_psd(psd, f"{caller} PSD")


def discretise_cdf(grid: SizeGrid, cdf_at_upper: NDArray[np.float64]) -> NDArray[np.float64]:
    """Retained fractions from a continuous passing curve evaluated at the sieves.

    Mass above the top sieve (if the curve is not 1 there) is put into the top class so that the
    result always sums to 1 exactly.
    """
    cum = np.array(cdf_at_upper, dtype=float)
    cum[..., 0] = 1.0
    return retained_from_passing(cum)


def rosin_rammler(grid: SizeGrid, x50_m: float, n: float) -> NDArray[np.float64]:
    """Rosin–Rammler PSD, passing P(x) = 1 − exp(−ln2·(x/x50)^n) (Kuz–Ram form with median x50)."""
    checks.positive("x50_m", x50_m)
    checks.positive("n", n)
    cdf = 1.0 - np.exp(-np.log(2.0) * (grid.upper_m / x50_m) ** n)
    return discretise_cdf(grid, cdf)


def swebrec(grid: SizeGrid, x50_m: float, xmax_m: float, b: float) -> NDArray[np.float64]:
    """Swebrec PSD (Ouchterlony 2005): P(x) = 1 / (1 + [ln(xmax/x) / ln(xmax/x50)]^b) for x < xmax."""
    for name, value in (("x50_m", x50_m), ("xmax_m", xmax_m), ("b", b)):
        checks.positive(name, value)
    if x50_m >= xmax_m:
        raise ValueError(f"swebrec x50_m ({x50_m!r}) must be smaller than xmax_m ({xmax_m!r})")
    x = np.minimum(grid.upper_m, xmax_m)
    with np.errstate(divide="ignore"):
        ratio = np.log(xmax_m / x) / np.log(xmax_m / x50_m)
        cdf = np.where(x >= xmax_m, 1.0, 1.0 / (1.0 + ratio**b))
    return discretise_cdf(grid, cdf)


def fractal(grid: SizeGrid, dmax_m: float, dimension: float = 2.5) -> NDArray[np.float64]:
    """Fractal (Turcotte 1986) grading F(d) = (d/dmax)^(3−D) for d ≤ dmax; D < 3."""
    checks.positive("dmax_m", dmax_m)
    checks.in_range("dimension", dimension, 0.0, 3.0, low_open=True, high_open=True)
    cdf = np.minimum(grid.upper_m / dmax_m, 1.0) ** (3.0 - dimension)
    return discretise_cdf(grid, cdf)


def from_table(grid: SizeGrid, size_m: ArrayLike, retained: ArrayLike) -> NDArray[np.float64]:
    """Map a sieve table (class upper sizes in m, retained fractions summing to 1) onto ``grid``.

    The table's cumulative passing is interpolated in log(size) at the grid's sieves.
    """
    sizes = np.asarray(size_m, dtype=float)
    table = check_psd(retained, "primary_psd.table.retained")
    if sizes.shape != table.shape or sizes.ndim != 1:
        raise ValueError("table size_m and retained must be 1-D lists of the same length")
    if np.any(sizes <= 0.0) or np.any(np.diff(sizes) >= 0.0):
        raise ValueError("table size_m must be positive and strictly descending")
    table_grid = SizeGrid(sizes) if sizes.size >= 2 else None
    if table_grid is None:
        raise ValueError("table needs at least two sizes")
    cdf = passing_at(table_grid, table, grid.upper_m)
    return discretise_cdf(grid, cdf)


def grid_from_config(size_classes: Mapping[str, Any]) -> SizeGrid:
    """The sieve series of the validated ``size_classes`` config section."""
    return sieve_series(size_classes["top_m"], size_classes["bottom_m"], size_classes["ratio"])


def primary_from_config(primary_psd: Mapping[str, Any], grid: SizeGrid) -> NDArray[np.float64]:
    """The primary PSD of the validated ``primary_psd`` config section on ``grid``."""
    p = primary_psd
    if p["model"] == "rosin_rammler":
        return rosin_rammler(grid, p["x50_m"], p["n"])
    if p["model"] == "swebrec":
        return swebrec(grid, p["x50_m"], p["xmax_m"], p["b"])
    return from_table(grid, p["size_m"], p["retained"])


SUMMARY_STATISTICS = ("p50_m", "p80_m", "percent_below_1mm", "percent_oversize")
"""The figures of a PSD: P50, P80 (m), % finer than 1 mm, % coarser than an oversize size."""


def psd_statistics(
    grid: SizeGrid, retained: ArrayLike, oversize_m: float | None = None
) -> NDArray[np.float64]:
    """:data:`SUMMARY_STATISTICS` of every PSD of ``retained`` (..., n) → (..., 4) (m, m, %, %); without
    ``oversize_m`` the first three (..., 3). % oversize is floored at 0 (passing a hair above 1 from
    round-off in the cumulative sum). The PSDs are not checked here (:func:`summary_statistics` checks
    its one PSD); the one implementation of the figures, for one PSD or a batch."""
    columns = [
        sizes_at_passing(grid, retained, 0.5),
        sizes_at_passing(grid, retained, 0.8),
        100.0 * passing_at_size(grid, retained, 1e-3),
    ]
    if oversize_m is not None:
        columns.append(100.0 * np.maximum(1.0 - passing_at_size(grid, retained, oversize_m), 0.0))
    return np.stack(columns, axis=-1)


def summary_statistics(
    grid: SizeGrid, retained: ArrayLike, oversize_m: float | None = None
) -> dict[str, float]:
    """P50 and P80 (m) and the percentage finer than 1 mm of one PSD; with ``oversize_m``, also the
    percentage coarser than it (``percent_oversize``): :func:`psd_statistics` of the checked PSD, as
    a batch of one (the same numbers as every PSD of a batch)."""
    checked = _single_psd(grid, retained, "summary_statistics")
    values = psd_statistics(grid, checked[None, :], oversize_m)[0]
    return {name: float(value) for name, value in zip(SUMMARY_STATISTICS[: values.size], values, strict=True)}
