"""The per-drawpoint, per-period fragmentation forecast (issue 20) from the hybrid prediction's outputs.

The periods are the reporting windows of ``mine.report_months`` (labels ``00-06mo``, …) until a
production schedule is given. Every number comes from existing DEM outputs: the drawpoint PSDs of
``cave/drawpoint_psds.csv``, the drawn elements of ``cave/drawn_elements.csv`` and the full draw log
(warm-up included). SI inside (m, kg); the tables carry their units in the column names (``COLUMNS``,
the one source of the wide table, its long form and its JSON description; docs/forecast.md).

* Oversize fragments per kt: Σ over the classes above ``oversize_m`` of mass fraction × 1e6 kg /
  (ρ_rock k_v d³), d the class's geometric-mean size and k_v the volume-shape factor (V = k_v d³). The
  class that straddles ``oversize_m`` counts with the part of its mass above ``oversize_m`` (the same
  log-size interpolation as ``percent_oversize``, so the counted fractions sum to % oversize / 100) at
  the geometric mean of ``oversize_m`` and its upper sieve.
* Height of draw (HOD): cumulative tonnes drawn from the drawpoint, warm-up included, over the
  column tonnes per metre above it, spacing_x·spacing_y·ρ_rock·(1 − n). Each element counts at the
  middle of its own mass (tonnes drawn before it plus half its own), so the mass-weighted mean over a
  period is the mean HOD of a continuous stream over the same tonnes, whatever the order within a step.
* A drawpoint that drew nothing in a period has 0 t and NaN for every statistic (and NaN HOD).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from cavefrag.cave.schedule_csv import drawpoint_name
from cavefrag.comminution.psd import SUMMARY_STATISTICS, SizeGrid, check_psd, psd_statistics
from cavefrag.core import checks
from cavefrag.hybrid.windows import Window

KG_PER_T = 1000.0
KG_PER_KT = 1e6


@dataclass(frozen=True)
class Column:
    """One column of the wide forecast table: its name (unit in the name), quantity, unit, meaning."""

    name: str
    quantity: str
    unit: str
    description: str


BAND = (
    "{} percentile of the {} over the uncertainty study's samples, DEM histories fixed (NaN without "
    "the study: docs/uncertainty.md)"
)
COLUMNS: tuple[Column, ...] = (
    Column("drawpoint", "drawpoint", "-", "drawpoint name DP01, DP02, … (index + 1)"),
    Column("drawpoint_index", "drawpoint_index", "-", "the sector's drawpoint index k = j·drawpoints_x + i"),
    Column(
        "period",
        "period",
        "-",
        "period label: the reporting window of mine.report_months (by default the schedule's periods)",
    ),
    Column("period_start_month", "period_start", "month", "first month of the period (months of the mine)"),
    Column("period_end_month", "period_end", "month", "end of the period, exclusive (months of the mine)"),
    Column("tonnes_t", "tonnes", "t", "ore drawn from the drawpoint in the period (0 if none)"),
    Column(
        "scheduled_t",
        "scheduled_tonnes",
        "t",
        "tonnes the schedule planned (cave.draw.schedule_csv, or the constant rates): tonnes_t within "
        "one element",
    ),
    Column("p50_m", "p50", "m", "size 50 % of the drawn mass passes (NaN if nothing drawn)"),
    Column("p80_m", "p80", "m", "size 80 % of the drawn mass passes (NaN if nothing drawn)"),
    Column("p80_m_p05", "p80_p05", "m", BAND.format("5th", "P80")),
    Column("p80_m_p95", "p80_p95", "m", BAND.format("95th", "P80")),
    Column("percent_below_1mm", "percent_below_1mm", "%", "mass percentage finer than 1 mm"),
    Column("percent_oversize", "percent_oversize", "%", "mass percentage coarser than cave.oversize_m"),
    Column("percent_oversize_p05", "percent_oversize_p05", "%", BAND.format("5th", "% oversize")),
    Column("percent_oversize_p95", "percent_oversize_p95", "%", BAND.format("95th", "% oversize")),
    Column("oversize_t", "oversize", "t", "tonnes coarser than cave.oversize_m: tonnes × % oversize / 100"),
    Column(
        "oversize_fragments_per_kt",
        "oversize_fragments",
        "1/kt",
        "expected fragments coarser than cave.oversize_m per 1000 t: Σ f_i 1e6 / (ρ k_v d_i³)",
    ),
    Column(
        "mean_height_of_draw_m",
        "mean_height_of_draw",
        "m",
        "mass-weighted mean HOD of the period's ore: cumulative t drawn (warm-up included) / column t per m",
    ),
)
BAND_COLUMNS = ("p80_m_p05", "p80_m_p95", "percent_oversize_p05", "percent_oversize_p95")
"""The band columns (5th and 95th percentiles), from the uncertainty study
(:mod:`cavefrag.studies.uncertainty.drawpoint_bands`)."""
KEY_COLUMNS = ("drawpoint", "drawpoint_index", "period", "period_start_month", "period_end_month")
"""The columns that name a row; the others are quantities (one row each in the long table)."""
LONG_COLUMNS = ("drawpoint", "period", "period_start_month", "period_end_month", "quantity", "value", "unit")
SAG_FEED_COLUMNS = ("period", "period_start_month", "period_end_month", *SUMMARY_STATISTICS)


def column_tonnes_per_m(
    spacing_x_m: float, spacing_y_m: float, rock_density_kg_m3: float, bulk_porosity: float
) -> float:
    """Tonnes of caved rock per metre of column above one drawpoint: s_x s_y ρ_rock (1 − n) / 1000."""
    for name, value in (("spacing_x_m", spacing_x_m), ("spacing_y_m", spacing_y_m)):
        checks.positive(name, value)
    checks.positive("rock_density_kg_m3", rock_density_kg_m3)
    checks.in_range("bulk_porosity", bulk_porosity, 0.0, 1.0, high_open=True)
    return spacing_x_m * spacing_y_m * rock_density_kg_m3 * (1.0 - bulk_porosity) / KG_PER_T


def heights_of_draw(draw_log: pd.DataFrame, tonnes_per_m: float) -> pd.Series:
    """HOD (m) of every element of the full draw log (``id, drawpoint, step, mass_kg``, warm-up
    included), indexed by id: tonnes drawn from its drawpoint before it (by step, then id) plus half its
    own, over ``tonnes_per_m``."""
    checks.positive("tonnes_per_m", tonnes_per_m)
    missing = sorted({"id", "drawpoint", "step", "mass_kg"} - set(draw_log.columns))
    if missing:
        raise ValueError(f"the draw log lacks column(s) {missing}")
    if not draw_log["id"].is_unique:
        raise ValueError("the draw log lists an element id twice")
    log = draw_log.sort_values(["drawpoint", "step", "id"], kind="stable")
    tonnes = log["mass_kg"].to_numpy(float) / KG_PER_T
    cumulative = log.assign(t=tonnes).groupby("drawpoint")["t"].cumsum().to_numpy(float)
    return pd.Series((cumulative - 0.5 * tonnes) / tonnes_per_m, index=log["id"].to_numpy(), name="hod_m")


def mean_heights_of_draw(
    drawn: pd.DataFrame, hod_by_id: pd.Series, n_periods: int, n_drawpoints: int
) -> NDArray[np.float64]:
    """Mass-weighted mean HOD (m) per (period, drawpoint) of the drawn elements (``id, drawpoint,
    mass_kg, window``: the period index); NaN where nothing was drawn."""
    unknown = ~drawn["id"].isin(hod_by_id.index)
    if unknown.any():
        raise ValueError(
            f"{int(unknown.sum())} drawn elements are not in the draw log (e.g. id "
            f"{drawn.loc[unknown, 'id'].iloc[0]})"
        )
    groups = drawn["window"].to_numpy(np.int64) * n_drawpoints + drawn["drawpoint"].to_numpy(np.int64)
    mass = drawn["mass_kg"].to_numpy(float)
    hod = hod_by_id.loc[drawn["id"]].to_numpy(float)
    size = n_periods * n_drawpoints
    total = np.bincount(groups, weights=mass, minlength=size)[:size]
    weighted = np.bincount(groups, weights=mass * hod, minlength=size)[:size]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(total > 0.0, weighted / total, np.nan)
    return mean.reshape(n_periods, n_drawpoints)


def oversize_weights(grid: SizeGrid, oversize_m: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per class, the share of its mass counted as oversize (1 above ``oversize_m``, the log-size
    interpolated part for the class that straddles it, linear in size in the pan, else 0) and the size d
    (m) it counts at (the class's geometric mean; for the straddling part √(oversize_m × upper))."""
    checks.positive("oversize_m", oversize_m)
    upper, lower = grid.upper_m, grid.lower_m
    share = np.zeros(grid.n)
    size = grid.representative_m.copy()
    share[lower >= oversize_m] = 1.0
    straddle = np.flatnonzero((lower < oversize_m) & (oversize_m < upper))
    for i in straddle:
        if lower[i] > 0.0:
            share[i] = np.log(upper[i] / oversize_m) / np.log(upper[i] / lower[i])
        else:  # the pan: passing is linear in size down to 0
            share[i] = (upper[i] - oversize_m) / upper[i]
        size[i] = np.sqrt(oversize_m * upper[i])
    return share, size


def oversize_fragments_per_kt(
    grid: SizeGrid,
    retained: ArrayLike,
    oversize_m: float,
    rock_density_kg_m3: float,
    shape_factor: float,
) -> NDArray[np.float64]:
    """Expected number of fragments coarser than ``oversize_m`` per 1000 t of every PSD of ``retained``
    (..., n): Σ_i f_i w_i × 1e6 kg / (ρ_rock k_v d_i³), with w_i and d_i of :func:`oversize_weights`."""
    checks.positive("rock_density_kg_m3", rock_density_kg_m3)
    checks.in_range("shape_factor", shape_factor, 0.0, 1.0, low_open=True)
    share, size = oversize_weights(grid, oversize_m)
    per_kg = share / (rock_density_kg_m3 * shape_factor * size**3)
    return np.asarray(retained, dtype=float) @ per_kg * KG_PER_KT


def drawpoint_arrays(
    drawpoint_psds: pd.DataFrame, labels: Sequence[str]
) -> tuple[SizeGrid, NDArray[np.float64], NDArray[np.float64]]:
    """The sieve grid, retained (periods, drawpoints, n) and mass (periods, drawpoints) (kg) of
    ``cave/drawpoint_psds.csv``, periods in the order of ``labels``."""
    missing = sorted({"window", "drawpoint", "mass_kg", "size_m", "retained"} - set(drawpoint_psds.columns))
    if missing:
        raise ValueError(f"the drawpoint PSD table lacks column(s) {missing}")
    found = list(dict.fromkeys(drawpoint_psds["window"]))
    if sorted(found) != sorted(labels):
        raise ValueError(f"the drawpoint PSDs have windows {found}, the periods are {list(labels)}")
    first = drawpoint_psds[(drawpoint_psds["window"] == labels[0]) & (drawpoint_psds["drawpoint"] == 0)]
    grid = SizeGrid(first["size_m"].to_numpy(float))
    n_dp = int(drawpoint_psds["drawpoint"].max()) + 1
    retained = np.full((len(labels), n_dp, grid.n), np.nan)
    mass = np.zeros((len(labels), n_dp))
    for (label, dp), rows in drawpoint_psds.groupby(["window", "drawpoint"], sort=False):
        if not np.allclose(rows["size_m"].to_numpy(float), grid.upper_m, rtol=1e-12, atol=0.0):
            raise ValueError(f"window {label}, drawpoint {dp}: another sieve grid than the first")
        k = labels.index(label)
        mass[k, dp] = float(rows["mass_kg"].iloc[0])
        retained[k, dp] = rows["retained"].to_numpy(float)
    return grid, retained, mass


def drawpoint_forecast(
    drawpoint_psds: pd.DataFrame,
    drawn: pd.DataFrame,
    draw_log: pd.DataFrame,
    windows: Sequence[Window],
    params: Mapping[str, Any],
    scheduled_t: NDArray[np.float64],
    bands: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """The wide table of :data:`COLUMNS`, one row per (drawpoint, period): ``params`` holds
    ``rock_density_kg_m3``, ``bulk_porosity``, ``oversize_m``, ``fragment_shape_factor``,
    ``spacing_x_m`` and ``spacing_y_m``; ``scheduled_t`` (periods, drawpoints) the planned tonnes;
    ``bands`` the uncertainty study's ``drawpoint_bands.csv`` (None: NaN bands). Rows in period order,
    then drawpoint."""
    labels = [w.label for w in windows]
    grid, retained, mass = drawpoint_arrays(drawpoint_psds, labels)
    n_p, n_dp = mass.shape
    drew = mass > 0.0
    check_psd(retained[drew], "drawpoint PSDs")
    stats = np.full((n_p, n_dp, len(SUMMARY_STATISTICS)), np.nan)
    stats[drew] = psd_statistics(grid, retained[drew], params["oversize_m"])
    fragments = np.full((n_p, n_dp), np.nan)
    fragments[drew] = oversize_fragments_per_kt(
        grid,
        retained[drew],
        params["oversize_m"],
        params["rock_density_kg_m3"],
        params["fragment_shape_factor"],
    )
    per_m = column_tonnes_per_m(
        params["spacing_x_m"], params["spacing_y_m"], params["rock_density_kg_m3"], params["bulk_porosity"]
    )
    hod = mean_heights_of_draw(drawn, heights_of_draw(draw_log, per_m), n_p, n_dp)
    tonnes = mass / KG_PER_T
    if np.shape(scheduled_t) != mass.shape:
        raise ValueError(
            f"scheduled tonnes of shape {np.shape(scheduled_t)} for {n_p} periods × {n_dp} drawpoints"
        )
    period, dp = np.divmod(np.arange(n_p * n_dp), n_dp)
    table = {
        "drawpoint": [drawpoint_name(int(k)) for k in dp],
        "drawpoint_index": dp,
        "period": [labels[k] for k in period],
        "period_start_month": [windows[k].start_month for k in period],
        "period_end_month": [windows[k].end_month for k in period],
        "tonnes_t": tonnes.ravel(),
        "scheduled_t": np.asarray(scheduled_t, dtype=float).ravel(),
        **{name: stats[..., j].ravel() for j, name in enumerate(SUMMARY_STATISTICS)},
        "oversize_t": (tonnes * stats[..., 3] / 100.0).ravel(),
        "oversize_fragments_per_kt": fragments.ravel(),
        "mean_height_of_draw_m": np.where(drew, hod, np.nan).ravel(),
    }
    wide = pd.DataFrame(table)
    wide = with_bands(wide, bands)
    return wide[[c.name for c in COLUMNS]]


def with_bands(wide: pd.DataFrame, bands: pd.DataFrame | None) -> pd.DataFrame:
    """``wide`` with the band columns of ``bands`` (matched on drawpoint and period; NaN where a row has
    none, e.g. a drawpoint that drew nothing, or every row without ``bands``)."""
    if bands is None:
        return wide.assign(**{name: np.nan for name in BAND_COLUMNS})
    missing = sorted({"drawpoint", "period", *BAND_COLUMNS} - set(bands.columns))
    if missing:
        raise ValueError(f"the drawpoint bands lack column(s) {missing}")
    keep = bands[["drawpoint", "period", *BAND_COLUMNS]]
    return wide.merge(keep, on=["drawpoint", "period"], how="left", validate="1:1")


def long_table(wide: pd.DataFrame) -> pd.DataFrame:
    """The tidy form of the wide table: one row per drawpoint, period and quantity of :data:`COLUMNS`
    (``quantity``, ``value``, ``unit``), in the wide table's row order."""
    quantities = [c for c in COLUMNS if c.name not in KEY_COLUMNS]
    frames = [
        wide[list(LONG_COLUMNS[:4])].assign(
            quantity=c.quantity, value=wide[c.name].to_numpy(float), unit=c.unit
        )
        for c in quantities
    ]
    # by the wide table's rows (period, then drawpoint), each row's quantities in COLUMNS order
    tidy = pd.concat(frames).sort_index(kind="stable").reset_index(drop=True)
    return tidy[list(LONG_COLUMNS)]


def columns_description() -> dict[str, dict[str, str]]:
    """The wide table's columns: name → unit and one-line description (``drawpoints_columns.json``)."""
    return {c.name: {"unit": c.unit, "description": c.description} for c in COLUMNS}


def sag_feed_table(
    psds: Sequence[tuple[SizeGrid, NDArray[np.float64]]], windows: Sequence[Window], oversize_m: float
) -> pd.DataFrame:
    """The SAG-feed forecast: the summary statistics of the blended draw's SAG-feed PSD per period
    (``psds``: one (grid, retained) per window)."""
    if len(psds) != len(windows):
        raise ValueError(f"{len(psds)} SAG-feed PSDs for {len(windows)} periods")
    rows = []
    for (grid, retained), window in zip(psds, windows, strict=True):
        values = psd_statistics(grid, check_psd(retained, f"SAG feed {window.label}")[None, :], oversize_m)[0]
        rows.append([window.label, window.start_month, window.end_month, *values])
    return pd.DataFrame(rows, columns=list(SAG_FEED_COLUMNS))


__all__ = [
    "COLUMNS",
    "Column",
    "column_tonnes_per_m",
    "columns_description",
    "drawpoint_arrays",
    "drawpoint_forecast",
    "drawpoint_name",
    "heights_of_draw",
    "long_table",
    "mean_heights_of_draw",
    "oversize_fragments_per_kt",
    "oversize_weights",
    "sag_feed_table",
]
