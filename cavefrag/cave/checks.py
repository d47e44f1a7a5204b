"""Config checks of the cave section a schema cannot express (sector, air gap, oversize, void ratio).

Each raises ``ValueError`` naming the key and the value; :mod:`cavefrag.config.semantics` runs them."""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

from cavefrag.cave import memory
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.schedule import first_row_beyond
from cavefrag.cave.schedule_csv import KG_PER_T, ScheduleError, ScheduleRow, params_rows
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution.checks import size_class_count
from cavefrag.comminution.compression import void_ratio_from_porosity
from cavefrag.core.errors import key_value

VOID_RATIO_TOLERANCE = 0.005
"""Largest accepted |e − n/(1 − n)| between ``cave.nominal.void_ratio`` e and ``mine.bulk_porosity`` n:
half a unit in the second decimal, so e may be written rounded to two decimals."""


def check_oversize_below_top(cave: Mapping[str, Any], top_m: float) -> None:
    """``cave.oversize_m`` must lie below the top sieve, or the % oversize would always be 0."""
    if not cave["oversize_m"] < top_m:
        raise ValueError(
            f"{key_value('cave.oversize_m', cave['oversize_m'])}: must be below the top sieve "
            f"({top_m:.4g} m, size_classes.top_m): nothing is coarser, so the % oversize would always be 0"
        )


def check_void_ratio(config: Mapping[str, Any]) -> None:
    """A given ``cave.nominal.void_ratio`` must agree with ``mine.bulk_porosity``."""
    given = config["cave"]["nominal"].get("void_ratio")
    porosity = config["mine"]["bulk_porosity"]
    derived = void_ratio_from_porosity(porosity)
    if given is not None and abs(given - derived) > VOID_RATIO_TOLERANCE:
        raise ValueError(
            f"{key_value('cave.nominal.void_ratio', given)}: inconsistent with mine.bulk_porosity = "
            f"{porosity!r}, which gives e = n/(1 − n) = {derived:.4f} "
            f"(tolerance ± {VOID_RATIO_TOLERANCE:g}); leave cave.nominal.void_ratio out to derive it"
        )


def check_air_gap_table(cave: Mapping[str, Any]) -> None:
    """``cave.air_gap_table``: as many heights as months, months strictly increasing."""
    table = cave.get("air_gap_table")
    if not table:
        return
    months, heights = table["months"], table["height_m"]
    if len(months) != len(heights):
        raise ValueError(
            f"{key_value('cave.air_gap_table.height_m', heights)}: {len(heights)} heights for "
            f"{len(months)} months"
        )
    if any(b <= a for a, b in itertools.pairwise(months)):
        raise ValueError(f"{key_value('cave.air_gap_table.months', months)}: must increase strictly")


def check_cave_sector(config: Mapping[str, Any]) -> None:
    """The DEM sector can be built (timestep, drawpoint rates and opening: ``CaveSetup.from_config``)
    and its run fits in this machine's memory (:mod:`cavefrag.cave.memory`; counted, not allocated)."""
    draw = draw_params(config)  # reads the schedule file once
    try:
        setup = CaveSetup.from_config(settle_params(config), draw)
    except ValueError as exc:
        if not str(exc).startswith("timestep "):
            raise
        dem = config["cave"]["dem"]
        key = "cave.dem.timestep_s" if dem.get("timestep_s") else "cave.dem.timestep_fraction"
        raise ValueError(f"{key_value(key, dem[key.rsplit('.', 1)[1]])}: {exc}") from exc
    estimate = memory.estimate_memory(
        setup, size_class_count(config["size_classes"]), int(config["cave"]["dem"].get("ranks", 1))
    )
    machine = memory.machine_memory_bytes()
    rows = params_rows(draw)
    if rows and estimate.total_bytes > memory.MEMORY_FRACTION * machine:
        check_schedule_capacity(setup, rows, estimate, machine)
    memory.check_memory(estimate, machine, setup.element_radius_m, config["size_classes"]["bottom_m"])


def check_schedule_capacity(
    setup: CaveSetup, rows: list[ScheduleRow], estimate: memory.MemoryEstimate, machine_bytes: int
) -> None:
    """:class:`ScheduleError` naming the first row by whose end the sector has drawn more than the
    DEM run can follow in ``machine_bytes`` (:func:`cavefrag.cave.memory.drawn_capacity_kg`)."""
    capacity_kg = memory.drawn_capacity_kg(setup, estimate, machine_bytes)
    row = first_row_beyond(rows, setup.schedule, capacity_kg) if capacity_kg > 0.0 else None
    if row is None:
        return  # the settled sector alone is too big: memory.check_memory names the key
    drawn_t = setup.schedule.kg_at(setup.schedule.warm_up_months + row.end_month) / KG_PER_T
    raise ScheduleError(
        setup.schedule.source,
        row.row,
        f"period_end_month = {row.end_month:g}: by then the sector has drawn {drawn_t:.3g} t (warm-up "
        f"included), more than the {capacity_kg / KG_PER_T:.3g} t whose elements the DEM run can follow "
        f"in {memory.MEMORY_FRACTION:.0%} of this machine's {machine_bytes / memory.GIB:.3g} GiB (the whole "
        f"schedule needs {estimate.describe()}); plan fewer months per run, or use larger elements",
    )
