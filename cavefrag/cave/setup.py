"""Cave-sector DEM parameters (DESIGN §7) and the slot values of ``liggghts_inputs/cave_sector.in``.

The spheres are *material elements* (radius ~1–2 m), not rock fragments: each carries the mine's
PSD as a sub-grid property and the DEM only gives it a path, stresses and strains. Contacts are
linear springs (``hooke/stiffness``, K_n and K_t in N/m) with rolling friction standing in for
angular fragments. DEM time is accelerated: every ``event_steps`` steps each drawpoint that is not
ahead of the sector's clock draws the elements in its extraction zone, and *mass drawn is the clock*
(months = mass drawn at a drawpoint / its draw rate). Caved rock enters at the top of the column as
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
from cavefrag.comminution.energy import bulk_density
from cavefrag.config import config_hash
from cavefrag.constants import STANDARD_GRAVITY_M_S2
from cavefrag.liggghts.decks import Choice, DeckPath, Records, SlotValue
from cavefrag.liggghts.timestep import (
    DECK_CHECK_SLACK,
    check_timestep,
    damping_ratio,
    linear_contact_time_s,
    rayleigh_time_s,
)
from cavefrag.shear_cell.setup import distinct_primes

TEMPLATE = "cave_sector.in"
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
DAYS_PER_MONTH = 365.25 / 12.0
SETTLE_DRAG_TIME_S = 1.0
"""Time scale m/γ of the viscous drag that damps the fill while it settles (removed for the last quarter)."""
TOP_UP_EVERY_S = 0.5
"""DEM time between top-ups of the column by caved rock entering at the top."""
FILL_FRACTION = 0.5
"""Solid fraction of the loose fill, taller than the column: it settles to about the column height."""
"""A month of draw is a twelfth of a Julian year (30.44 days)."""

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

SETTLE_CONFIG_KEYS: dict[str, tuple[str, ...]] = {
    "mine": ("rock_density_kg_m3", "bulk_porosity"),
    "cave": ("sector", "dem"),
    "numerics": ("rayleigh_fraction",),
}
"""Every config value the settle reads; the settled sector is keyed by the hash of exactly these."""
DRAW_CONFIG_KEYS: dict[str, tuple[str, ...]] = {
    "mine": ("draw_rate_t_per_day", "report_months"),
    "cave": ("draw",),
}
"""What the draw reads in addition; a schedule change re-runs the draw, not the fill."""
NO_DRAW = {"mine": {"draw_rate_t_per_day": 300.0, "report_months": [1.0]},
           "cave": {"draw": {"rate_factors": None, "event_steps": 400, "extraction_height_m": None,
                             "sample_every_events": 1}}}  # fmt: skip
"""Draw values of a setup that only settles (they do not enter the settle deck)."""


def _select(cfg: Mapping[str, Any], keys: Mapping[str, tuple[str, ...]]) -> dict[str, dict[str, Any]]:
    return {section: {k: cfg[section][k] for k in names} for section, names in keys.items()}


def settle_params(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The settle's values of a validated config: ``{section: {key: value}}`` (MPI ranks left out:
    they change the speed, not the result)."""
    params = _select(cfg, SETTLE_CONFIG_KEYS)
    params["cave"]["dem"] = {k: v for k, v in params["cave"]["dem"].items() if k != "ranks"}
    return params


def draw_params(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The draw's own values of a validated config (besides :func:`settle_params`)."""
    return _select(cfg, DRAW_CONFIG_KEYS)


@dataclass(frozen=True)
class CaveDemKeys:
    """What the settle, the draw and the histories of one config read, and the hashes that key their
    results (each run re-runs only when what it reads changes)."""

    settle: dict[str, Any]
    draw: dict[str, Any]
    zones: dict[str, Any]

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> CaveDemKeys:
        return cls(settle_params(cfg), draw_params(cfg), dict(cfg["cave"]["zones"]))

    @property
    def settle_hash(self) -> str:
        return config_hash(self.settle)

    @property
    def draw_hash(self) -> str:
        return config_hash({"settle": self.settle, "draw": self.draw})

    @property
    def histories_hash(self) -> str:
        return config_hash({"draw": self.draw_hash, "zones": self.zones})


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
    rates_kg_per_month: tuple[float, ...]
    draw_months: float
    event_steps: int
    extraction_height_m: float
    sample_every_events: int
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
        """From :func:`settle_params` and :func:`draw_params` of a validated config (no ``draw``: a
        setup that only settles)."""
        draw = draw or NO_DRAW
        mine = {**settle["mine"], **draw["mine"]}
        numerics = settle["numerics"]
        sector, contact, draw = settle["cave"]["sector"], settle["cave"]["dem"], draw["cave"]["draw"]
        radius = sector["element_radius_m"]
        largest = 2.0 * radius * (1.0 + sector["radius_spread"])
        opening = max(sector["opening_m"], MIN_OPENING_DIAMETERS * largest)
        geometry = SectorGeometry(
            **{f.name: sector[f.name] for f in dataclasses.fields(SectorGeometry) if f.name != "opening_m"},
            opening_m=opening,
        )
        factors = draw["rate_factors"] or [1.0] * geometry.n_drawpoints
        if len(factors) != geometry.n_drawpoints:
            raise ValueError(
                f"config key 'cave.draw.rate_factors' = {list(factors)!r}: {len(factors)} values but the "
                f"sector has {geometry.n_drawpoints} drawpoints "
                f"({geometry.drawpoints_x} × {geometry.drawpoints_y})"
            )
        rate = mine["draw_rate_t_per_day"] * 1000.0 * DAYS_PER_MONTH
        provisional = cls(
            geometry=geometry,
            mine_opening_m=sector["opening_m"],
            boundary=sector["boundary"],
            element_radius_m=radius,
            radius_spread=sector["radius_spread"],
            density_kg_m3=mine["rock_density_kg_m3"],
            solid_fraction=1.0 - mine["bulk_porosity"],
            rates_kg_per_month=tuple(float(rate * f) for f in factors),
            draw_months=float(max(mine["report_months"])),
            event_steps=draw["event_steps"],
            extraction_height_m=draw["extraction_height_m"] or 3.0 * radius,
            sample_every_events=draw["sample_every_events"],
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
    def total_rate_kg_per_month(self) -> float:
        return float(sum(self.rates_kg_per_month))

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
        return 0.5 * sum(4.0 / 3.0 * math.pi * r**3 for r in (self.radius_small_m, self.radius_large_m))

    def fill_height_m(self, fraction: float) -> float:
        """Height of a loose fill at solid ``fraction`` holding the settled sector's elements."""
        volume = self.expected_elements() * self.mean_element_volume_m3
        return volume / (fraction * self.geometry.footprint_m2)

    def max_events(self) -> int:
        """Upper bound of extraction events for the draw (the deck stops at the final month)."""
        drawn = self.total_rate_kg_per_month * self.draw_months
        small = self.element_mass_kg(self.radius_small_m)
        return int(10 * drawn / small / self.geometry.n_drawpoints) + 100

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
    rate_kg_per_month: float


def drawpoint_zones(setup: CaveSetup) -> list[DrawpointZone]:
    boxes = setup.geometry.openings_m()
    return [
        DrawpointZone(k, *map(float, box), rate)
        for k, (box, rate) in enumerate(zip(boxes, setup.rates_kg_per_month, strict=True))
    ]


MESH_FILES = {
    "floor_mesh": "meshes/floor.stl",
    "gate_mesh": "meshes/gates.stl",
    "wall_mesh": "meshes/walls.stl",
}
SETTLE_FILES = {**MESH_FILES, "restart_file": "settled.restart", "settle_file": "settle.txt"}
DRAW_FILES = {
    **MESH_FILES,
    "restart_file": "settled.restart",  # copied from the settle folder with the meshes
    "frame_dump": "frames/frame_*.bin",
    "drawn_prefix": "drawn/dp",
    "drawn_restart_file": "drawn.restart",
}


def deck_values(setup: CaveSetup, files: Mapping[str, str]) -> dict[str, SlotValue]:
    """Slot values of the cave deck (numbers, fixed choices and safe paths only)."""
    g = setup.geometry
    r_large = setup.radius_large_m
    top = g.top_m
    top_layer = 4.0 * r_large
    seeds = distinct_primes(setup.seed, 5)
    zones = drawpoint_zones(setup)
    values: dict[str, SlotValue] = {
        "boundary_x": Choice("p" if setup.boundary == "periodic" else "f", ("p", "f")),
        "walls": int(setup.boundary == "walls"),
        "length_x_m": g.length_x_m,
        "length_y_m": g.length_y_m,
        "box_bottom_m": -2.0 * r_large,
        "box_top_m": g.drawbell_depth_m + 2.0 * r_large + setup.fill_height_m(FILL_FRACTION),
        "skin_m": 0.3 * setup.element_radius_m,
        "kn_n_per_m": setup.kn_n_per_m,
        "kt_n_per_m": setup.kt_n_per_m,
        "gamman_per_s": setup.gamman_per_s,
        "youngs_modulus_pa": setup.youngs_modulus_pa,
        "poisson_ratio": setup.poisson_ratio,
        "restitution": setup.restitution,
        "friction": setup.friction,
        "rolling_friction": setup.rolling_friction,
        "timestep_s": setup.timestep_s,
        "rayleigh_fraction": setup.rayleigh_fraction * DECK_CHECK_SLACK,
        "gravity_m_s2": STANDARD_GRAVITY_M_S2,
        "density_kg_m3": setup.density_kg_m3,
        "radius_small_m": setup.radius_small_m,
        "radius_large_m": r_large,
        "seed_small": seeds[0],
        "seed_large": seeds[1],
        "seed_distribution": seeds[2],
        "seed_fill": seeds[3],
        "seed_top": seeds[4],
        "fill_bottom_m": g.drawbell_depth_m + r_large,
        "fill_top_m": g.drawbell_depth_m + r_large + setup.fill_height_m(FILL_FRACTION),
        "fill_fraction": FILL_FRACTION,
        "top_layer_bottom_m": top - top_layer,
        "top_m": top,
        "top_up_fraction": 0.45,
        "top_up_every": math.ceil(TOP_UP_EVERY_S / setup.timestep_s),
        "settle_fill_steps": setup.settle_steps // 2,
        "settle_damp_steps": setup.settle_steps // 4,
        "settle_rest_steps": setup.settle_steps - setup.settle_steps // 2 - setup.settle_steps // 4,
        "settle_drag_n_s_per_m": setup.element_mass_kg(setup.element_radius_m) / SETTLE_DRAG_TIME_S,
        "thermo_every": 10 * max(setup.settle_steps // 200, 10),
        "average_count": max(setup.settle_steps // 200, 10),
        "event_steps": setup.event_steps,
        "sample_every_steps": setup.event_steps * setup.sample_every_events,
        "max_events": setup.max_events(),
        "hang_up_idle_events": setup.hang_up_idle_events(),
        "total_rate_kg_per_month": setup.total_rate_kg_per_month,
        "draw_months": setup.draw_months,
        "extraction_bottom_m": -r_large,
        "extraction_top_m": setup.extraction_height_m,
        "zones": Records(
            tuple(
                {"k": z.index, "x0": z.x0, "x1": z.x1, "y0": z.y0, "y1": z.y1, "rate": z.rate_kg_per_month}
                for z in zones
            )
        ),
    }
    values.update({name: DeckPath(path) for name, path in files.items()})
    return values


def air_gap_at(months: np.ndarray, air_gap_m: float, table: Mapping[str, Any] | None) -> np.ndarray:
    """Air gap (m) at each draw month: constant ``air_gap_m``, or linear in the table (constant beyond)."""
    months = np.asarray(months, dtype=float)
    if not table:
        return np.full(months.shape, float(air_gap_m))
    return np.interp(months, np.asarray(table["months"], float), np.asarray(table["height_m"], float))
