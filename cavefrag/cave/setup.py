"""Cave-sector DEM parameters (docs/design.md §7) and the slot values of ``liggghts_inputs/cave_sector.in``.

The spheres are *material elements* (radius ~1–2 m), not rock fragments: each carries the mine's
PSD as a sub-grid property and the DEM only gives it a path, stresses and strains. Contacts are
linear springs (``hooke/stiffness``, K_n and K_t in N/m) with rolling friction standing in for
angular fragments. DEM time is accelerated: every ``event_steps`` steps each drawpoint that is not
ahead of the sector's clock draws the elements in its extraction zone, and *mass drawn is the clock*
(months = the schedule's inverse of the mass drawn at a drawpoint, :mod:`cavefrag.cave.schedule`;
mass / rate at a constant rate). Caved rock enters at the top of the column as
it draws down (``fix insert/pack`` topping up a layer under the column top).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cavefrag.cave.geometry import SectorGeometry
from cavefrag.cave.packing import mean_element_volume_m3
from cavefrag.cave.schedule import DrawSchedule, draw_schedule
from cavefrag.cave.schedule_csv import params_rows
from cavefrag.comminution.energy import bulk_density
from cavefrag.liggghts.timestep import (
    check_timestep,
    damping_ratio,
    linear_contact_time_s,
    rayleigh_time_s,
)

BOUNDARIES = ("periodic", "walls")
HANG_UP_IDLE_S = 600.0
"""DEM time (s) with no element drawn at any drawpoint after which the draw is a hang-up. Flow through
a drawpoint is intermittent: arches form and break, and the CI sector (one drawpoint, R = 1.5 m) drew
in only 37 of 123 events, its longest pause 86 events (89 s) before it flowed again. 600 s is ~7×
that. Before this bound a hung-up 12-month draw ran to ``max_events`` (46 844 events, 12 000 s, 24 min
of wall time) before it failed (speed_accuracy study, event_steps = 200)."""

MIN_OPENING_DIAMETERS = 3.0
"""The DEM opening is at least this many largest-element diameters: material elements arch over a
narrower opening and the draw stops (a 4.5 m opening is 1.3 diameters of 1.7 m radius elements)."""
SETTLE_DRAG_TIME_S = 1.0
"""Time scale m/γ of the viscous drag that damps the fill while it settles (removed for the last quarter)."""
TOP_UP_EVERY_S = 0.5
"""DEM time between the settle's checks for a top-up layer (the draw checks after every event)."""

FRAME_COLUMNS = (
    "id",
    "radius",
    "mass",
    "x",
    "y",
    "z",
    "c_sa[1]",
    "c_sa[2]",
    "c_sa[3]",
    "c_sa[4]",
    "c_sa[5]",
    "c_sa[6]",
)
"""Columns of the sampled element frames (binary dumps have no header: checked before reading)."""
DRAWN_COLUMNS = ("id", "radius", "mass", "x", "y", "z")
"""Columns of the per-event files of drawn elements."""

NO_DRAW = {"mine": {"draw_rate_t_per_day": 300.0, "report_months": [1.0]},
           "cave": {"draw": {"rate_factors": None, "event_steps": 400, "extraction_height_m": None,
                             "sample_every_events": 1, "energy_every_steps": 100,
                             "warm_up_columns": 0.0}}}  # fmt: skip
"""Draw values of a setup that only settles (they do not enter the settle deck)."""


@dataclass(frozen=True)
class CaveSetup:
    """Validated cave-sector DEM parameters (SI). Build with :meth:`from_config`."""

    geometry: SectorGeometry
    mine_opening_m: float
    boundary: str
    element_radius_m: float
    radius_spread: float
    density_kg_m3: float
    solid_fraction: float
    schedule: DrawSchedule  # each drawpoint's cumulative scheduled mass by DEM month
    draw_months: float  # DEM months drawn: the warm-up and the mine's reporting months
    event_steps: int
    extraction_height_m: float
    sample_every_events: int
    energy_every_steps: int
    kn_n_per_m: float
    kt_n_per_m: float
    restitution: float
    friction: float
    rolling_friction: float
    youngs_modulus_pa: float
    poisson_ratio: float
    settle_s: float
    seed: int
    timestep_s: float
    rayleigh_fraction: float
    hang_up_idle_s: float = 0.0  # 0: HANG_UP_IDLE_S

    @classmethod
    def from_config(
        cls, settle: Mapping[str, Mapping[str, Any]], draw: Mapping[str, Mapping[str, Any]] | None = None
    ) -> CaveSetup:
        """From :func:`~cavefrag.cave.keys.settle_params` and :func:`~cavefrag.cave.keys.draw_params`
        of a validated config (no ``draw``: a setup that only settles)."""
        draw = draw or NO_DRAW
        mine = {**settle["mine"], **draw["mine"]}
        rows = params_rows(draw)
        numerics = settle["numerics"]
        sector, contact, draw = settle["cave"]["sector"], settle["cave"]["dem"], draw["cave"]["draw"]
        radius = sector["element_radius_m"]
        largest = 2.0 * radius * (1.0 + sector["radius_spread"])
        opening = max(sector["opening_m"], MIN_OPENING_DIAMETERS * largest)
        spacing = min(sector["spacing_x_m"], sector["spacing_y_m"])
        if opening > sector["opening_m"] and opening >= spacing:
            raise ValueError(
                f"config key 'cave.sector.element_radius_m' = {radius!r}: the DEM opening must be at least "
                f"{MIN_OPENING_DIAMETERS:g} largest-element diameters ({opening:.3g} m, for the opening_m of "
                f"{sector['opening_m']:.3g} m), which does not fit the drawpoint spacing of {spacing:.3g} m; "
                "use smaller elements or a wider spacing"
            )
        geometry = SectorGeometry(
            **{f.name: sector[f.name] for f in dataclasses.fields(SectorGeometry) if f.name != "opening_m"},
            opening_m=opening,
        )
        column_kg = (
            geometry.footprint_m2
            * geometry.column_height_m
            * mine["rock_density_kg_m3"]
            * (1.0 - mine["bulk_porosity"])
        )
        schedule = draw_schedule(geometry.n_drawpoints, column_kg, mine, draw, rows)
        draw_months = schedule.warm_up_months + float(max(mine["report_months"]))
        provisional = cls(
            geometry=geometry,
            mine_opening_m=sector["opening_m"],
            boundary=sector["boundary"],
            element_radius_m=radius,
            radius_spread=sector["radius_spread"],
            density_kg_m3=mine["rock_density_kg_m3"],
            solid_fraction=1.0 - mine["bulk_porosity"],
            schedule=schedule,
            draw_months=draw_months,
            event_steps=draw["event_steps"],
            extraction_height_m=draw["extraction_height_m"] or 3.0 * radius,
            sample_every_events=draw["sample_every_events"],
            energy_every_steps=draw["energy_every_steps"],
            kn_n_per_m=contact["kn_n_per_m"],
            kt_n_per_m=contact["kt_ratio"] * contact["kn_n_per_m"],
            restitution=contact["restitution"],
            friction=contact["friction"],
            rolling_friction=contact["rolling_friction"],
            youngs_modulus_pa=contact["youngs_modulus_pa"],
            poisson_ratio=contact["poisson_ratio"],
            settle_s=contact["settle_s"],
            seed=contact["seed"],
            timestep_s=math.nan,
            rayleigh_fraction=numerics["rayleigh_fraction"],
        )
        dt = contact["timestep_s"] or contact["timestep_fraction"] * min(provisional.time_limits_s().values())
        setup = dataclasses.replace(provisional, timestep_s=float(dt))
        setup.check()
        return setup

    @property
    def radius_small_m(self) -> float:
        return self.element_radius_m * (1.0 - self.radius_spread)

    @property
    def radius_large_m(self) -> float:
        return self.element_radius_m * (1.0 + self.radius_spread)

    def element_mass_kg(self, radius_m: float) -> float:
        return self.density_kg_m3 * 4.0 / 3.0 * math.pi * radius_m**3

    @property
    def bulk_density_kg_m3(self) -> float:
        return float(bulk_density(self.density_kg_m3, 1.0 - self.solid_fraction))

    @property
    def gamman_per_s(self) -> float:
        """Normal damping (1/s, times m_eff in LIGGGHTS) giving the restitution for mean pairs."""
        m_eff = 0.5 * self.element_mass_kg(self.element_radius_m)
        return 2.0 * damping_ratio(self.restitution) * math.sqrt(self.kn_n_per_m / m_eff)

    def time_limits_s(self) -> dict[str, float]:
        """Rayleigh time and linear contact time of the smallest elements."""
        m_eff = 0.5 * self.element_mass_kg(self.radius_small_m)
        return {
            "Rayleigh time": rayleigh_time_s(
                self.radius_small_m, self.density_kg_m3, self.youngs_modulus_pa, self.poisson_ratio
            ),
            "linear contact time": linear_contact_time_s(m_eff, self.kn_n_per_m, self.restitution),
        }

    def check(self) -> None:
        """Refuse a timestep beyond the critical times and an opening an element cannot pass."""
        check_timestep(self.timestep_s, self.time_limits_s(), self.rayleigh_fraction)
        if self.event_steps % self.energy_every_steps:
            raise ValueError(
                f"config key 'cave.draw.energy_every_steps' = {self.energy_every_steps!r} must divide "
                f"cave.draw.event_steps = {self.event_steps!r} (the energy budget is closed at every event)"
            )
        if self.geometry.opening_m < 2.0 * self.radius_large_m:
            raise ValueError(
                f"config key 'cave.sector.opening_m' = {self.geometry.opening_m!r}: narrower than the "
                f"largest element ({2.0 * self.radius_large_m:.3g} m across)"
            )
        slope_m = 0.5 * (min(self.geometry.spacing_x_m, self.geometry.spacing_y_m) - self.geometry.opening_m)
        if self.radius_large_m >= slope_m:
            raise ValueError(
                f"config key 'cave.sector.element_radius_m' = {self.element_radius_m!r}: the DEM opening "
                f"({self.geometry.opening_m:.3g} m, at least {MIN_OPENING_DIAMETERS} element diameters) and "
                f"the apex-pillar strips (one element radius) leave no drawbell slope at a drawpoint "
                f"spacing of {min(self.geometry.spacing_x_m, self.geometry.spacing_y_m):.3g} m; use smaller "
                "elements or a wider spacing"
            )

    def section_geometry(self) -> dict[str, float]:
        """What the section charts draw: the drawpoint grid, the DEM's drawbell and the element size."""
        return {
            **dataclasses.asdict(self.geometry),
            "pillar_margin_m": self.radius_large_m,
            "element_radius_m": self.element_radius_m,
        }

    @property
    def warm_up_months(self) -> float:
        """DEM months drawn before the mine's month 0 (``cave.draw.warm_up_columns``): the schedule's."""
        return self.schedule.warm_up_months

    @property
    def drawn_kg(self) -> float:
        """Mass the sector draws (kg): its schedule up to :attr:`draw_months`."""
        return self.schedule.kg_at(self.draw_months)

    @property
    def extraction_zone_kg(self) -> float:
        """Bulk mass of one drawpoint's extraction zone (the opening's square up to
        ``extraction_height_m``): about what one extraction draws, the DEM's draw quantum."""
        g = self.geometry
        return g.opening_m**2 * self.extraction_height_m * self.bulk_density_kg_m3

    @property
    def settle_steps(self) -> int:
        return math.ceil(self.settle_s / self.timestep_s)

    def expected_elements(self) -> int:
        """Elements in the settled sector at the bulk solid fraction (column + drawbells)."""
        g = self.geometry
        cell, opening = g.spacing_x_m * g.spacing_y_m, g.opening_m**2
        bell = g.n_drawpoints * g.drawbell_depth_m / 3.0 * (cell + opening + math.sqrt(cell * opening))
        volume = (g.footprint_m2 * g.column_height_m + bell) * self.solid_fraction
        return int(volume / self.mean_element_volume_m3)

    @property
    def mean_element_volume_m3(self) -> float:
        """Mean element volume: half of the elements of each radius (:mod:`cavefrag.cave.packing`)."""
        return mean_element_volume_m3(self.radius_small_m, self.radius_large_m)

    def max_events(self) -> int:
        """Upper bound of extraction events for the draw (the deck stops at the final month)."""
        most = max(float(p.kg_at(self.draw_months)) for p in self.schedule.plans)
        return int(10 * most / self.element_mass_kg(self.radius_small_m)) + 100

    def hang_up_idle_events(self) -> int:
        """Consecutive events without any element drawn after which the deck stops the draw as hung
        up (:data:`HANG_UP_IDLE_S` of DEM time)."""
        return math.ceil((self.hang_up_idle_s or HANG_UP_IDLE_S) / (self.event_steps * self.timestep_s))


@dataclass(frozen=True)
class DrawpointZone:
    """Extraction zone of one drawpoint: the opening's footprint up to ``extraction_height_m``."""

    index: int
    x0: float
    x1: float
    y0: float
    y1: float


def drawpoint_zones(setup: CaveSetup) -> list[DrawpointZone]:
    return [DrawpointZone(k, *map(float, box)) for k, box in enumerate(setup.geometry.openings_m())]


def air_gap_at(months: np.ndarray, air_gap_m: float, table: Mapping[str, Any] | None) -> np.ndarray:
    """Air gap (m) at each draw month: constant ``air_gap_m``, or linear in the table (constant beyond)."""
    months = np.asarray(months, dtype=float)
    if not table:
        return np.full(months.shape, float(air_gap_m))
    return np.interp(months, np.asarray(table["months"], float), np.asarray(table["height_m"], float))
