"""The cave deck's slot values and the element files it reads (``liggghts_inputs/cave_sector.in``).

:func:`deck_values` gives every ``{{slot}}`` of the template a checked number, fixed-choice name or
safe path; :func:`write_element_files` writes the fill and the top-up layers that the deck reads with
``read_data … add`` (:mod:`cavefrag.cave.packing`), the same at any MPI rank count.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

from cavefrag.cave.energy_dumps import (
    ATOM_COLUMNS,
    ENERGY_FILES,
    PAIR_COLUMNS,
    PAIR_KEYWORDS,
    WALL_COLUMNS,
    WALL_KEYWORDS,
    energy_columns,
)
from cavefrag.cave.keys import DECK_SOURCES
from cavefrag.cave.packing import (
    FILL_STREAM,
    LAYER_FILL_FRACTION,
    LAYER_THICKNESS_RADII,
    SETTLE_STREAM,
    Slab,
    random_packing,
    write_data_file,
)
from cavefrag.cave.schedule import DrawpointPlan
from cavefrag.cave.setup import SETTLE_DRAG_TIME_S, TOP_UP_EVERY_S, CaveSetup, drawpoint_zones
from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from cavefrag.liggghts.decks import Choice, DeckPath, Identifiers, Records, SlotValue
from cavefrag.liggghts.timestep import DECK_CHECK_SLACK

TEMPLATE = DECK_SOURCES[0].name
MESH_FILES = {
    "floor_mesh": "meshes/floor.stl",
    "gate_mesh": "meshes/gates.stl",
    "wall_mesh": "meshes/walls.stl",
}
SETTLE_FILES = {
    **MESH_FILES,
    "restart_file": "settled.restart",
    "settle_file": "settle.txt",
    "fill_file": "fill.data",
    "layer_prefix": "top_up/settle_",
}
DRAW_FILES = {
    **MESH_FILES,
    "restart_file": "settled.restart",  # copied from the settle folder with the meshes
    "frame_dump": "frames/frame_*.bin",
    "drawn_prefix": "drawn/dp",
    "drawn_restart_file": "drawn.restart",
    "layer_prefix": "top_up/draw_",
    **ENERGY_FILES,
}
OPEN_END_KG = 1.0e300
"""The upper end of a clock's last segment in the deck (a plan's tail has none; LIGGGHTS reads 1e+300)."""
FILL_SOLID_FRACTION = 0.6
"""Solid fraction that sizes the fill: what the DEM's column settles to (0.598 measured on the
default sector), not the mine's bulk porosity, so that little stands above the column top to be
trimmed; a shortfall is topped up during the settle."""
SETTLE_TOP_UP_SHARE = 0.5
"""The settle's top-up layers hold at most this share of the fill (it compacts by ~20 %)."""
DRAW_LAYER_MARGIN = 1.5
KE_TOLERANCE = 1.0e-6
"""At rest: kinetic energy below this fraction of m g H (the column's weight times its height)."""
SETTLE_EXTENSIONS = 6
"""Further damped + undamped quarters of the settle the deck may add while the column is still
moving (a short column rings longer after the drag is lifted than a tall one). The deck tests the
value that :func:`cavefrag.cave.runs.check_settled` tests: the last averaged row of the settle log
(kinetic energy over weight × column top)."""
"""Draw layers written: this × the layers that the most elements the draw can take would need."""


def _slab(setup: CaveSetup, z0_m: float, z1_m: float) -> Slab:
    g = setup.geometry
    periodic = setup.boundary == "periodic"
    return Slab(g.length_x_m, g.length_y_m, periodic, setup.radius_small_m, setup.radius_large_m, z0_m, z1_m)


def fill_count(setup: CaveSetup) -> int:
    """Elements of the fill: the column and drawbells at :data:`FILL_SOLID_FRACTION`."""
    return round(setup.expected_elements() * FILL_SOLID_FRACTION / setup.solid_fraction)


def fill_slab(setup: CaveSetup) -> Slab:
    """The loose fill's centres: from one largest radius above the apex pillars up, as high as
    :func:`fill_count` elements need at the random fill's solid fraction."""
    z0 = setup.geometry.drawbell_depth_m + setup.radius_large_m
    return _slab(setup, z0, z0 + _slab(setup, z0, z0).height_for(fill_count(setup)))


def layer_slab(setup: CaveSetup) -> Slab:
    """A top-up layer's centres: a band centred on the column top, :data:`LAYER_THICKNESS_RADII`
    largest radii high with the radii. Read in whenever the column's surface has fallen below the
    band by two radii (:func:`layer_check_bottom_m`), it keeps the surface within about ±3.5 R_large
    of the column top, at the top on average."""
    top, half = setup.geometry.top_m, 0.5 * (LAYER_THICKNESS_RADII - 2.0) * setup.radius_large_m
    return _slab(setup, top - half, top + half)


def layer_check_bottom_m(setup: CaveSetup) -> float:
    """The deck reads the next layer when no element centre is above this height: the layer's
    centres are then more than two largest radii above every element of the column."""
    return layer_slab(setup).z0_m - 2.0 * setup.radius_large_m


def layer_size(setup: CaveSetup) -> int:
    """Elements in one top-up layer (and the size of its block of IDs)."""
    return layer_slab(setup).capacity(LAYER_FILL_FRACTION)


def settle_layer_count(setup: CaveSetup) -> int:
    """Top-up layers written for the settle."""
    return math.ceil(SETTLE_TOP_UP_SHARE * fill_count(setup) / layer_size(setup)) + 4


def draw_layer_count(setup: CaveSetup) -> int:
    """Top-up layers written for the draw: enough for the mass drawn counted in small elements (an
    upper bound of the count drawn), each drawpoint's last event and :data:`DRAW_LAYER_MARGIN`."""
    drawn = setup.drawn_kg / setup.element_mass_kg(setup.radius_small_m)
    return math.ceil(DRAW_LAYER_MARGIN * drawn / layer_size(setup)) + setup.geometry.n_drawpoints + 4


def layer_first_id(setup: CaveSetup, stream: int, index: int) -> int:
    """First ID of top-up layer ``index`` of ``stream``: after the fill, the settle's layers, then
    the draw's."""
    before = index if stream == SETTLE_STREAM else settle_layer_count(setup) + index
    return fill_count(setup) + 1 + before * layer_size(setup)


def box_top_m(setup: CaveSetup) -> float:
    """Top of the simulation box: two largest radii above the highest centre of the fill or a layer."""
    return max(fill_slab(setup).z1_m, layer_slab(setup).z1_m) + 2.0 * setup.radius_large_m


def write_element_files(setup: CaveSetup, workdir: str | Path, stream: int) -> int:
    """The fill (settle only) and the top-up layers of ``stream`` (settle or draw) under ``workdir``,
    as the deck names them; returns the number of layers written."""
    workdir, seed, density = Path(workdir), setup.seed, setup.density_kg_m3
    if stream == SETTLE_STREAM:
        slab = fill_slab(setup)
        fill = random_packing(slab, fill_count(setup), 1, density, seed, FILL_STREAM, 0)
        write_data_file(workdir / SETTLE_FILES["fill_file"], fill, slab)
        layers, prefix = settle_layer_count(setup), SETTLE_FILES["layer_prefix"]
    else:
        layers, prefix = draw_layer_count(setup), DRAW_FILES["layer_prefix"]
    slab, size = layer_slab(setup), layer_size(setup)
    for k in range(layers):
        layer = random_packing(slab, size, layer_first_id(setup, stream, k), density, seed, stream, k)
        write_data_file(workdir / f"{prefix}{k}.data", layer, slab)
    return layers


def clock_records(plan: DrawpointPlan) -> tuple[dict[str, SlotValue], ...]:
    """The deck's clock of ``plan``: a record per segment that draws (j from 1, after i = j − 1; the
    tail's open end written as :data:`OPEN_END_KG`), evaluated as :meth:`DrawpointPlan.month_of`."""
    return tuple(
        {"j": j, "i": j - 1, "m0": m0, "m1": min(m1, OPEN_END_KG), "t0": t0, "rate": rate}
        for j, (m0, m1, t0, rate) in enumerate(plan.segments(), start=1)
    )


def deck_values(setup: CaveSetup, files: Mapping[str, str]) -> dict[str, SlotValue]:
    """Slot values of the cave deck (numbers, fixed choices and safe paths only)."""
    g = setup.geometry
    r_large = setup.radius_large_m
    zones = drawpoint_zones(setup)
    plan_segments = [clock_records(plan) for plan in setup.schedule.plans]
    sector = clock_records(setup.schedule.sector())
    top_up_every = math.ceil(TOP_UP_EVERY_S / setup.timestep_s)
    fill_steps = setup.settle_steps // 2
    values: dict[str, SlotValue] = {
        "boundary_x": Choice("p" if setup.boundary == "periodic" else "f", ("p", "f")),
        "walls": int(setup.boundary == "walls"),
        "length_x_m": g.length_x_m,
        "length_y_m": g.length_y_m,
        "box_bottom_m": -2.0 * r_large,
        "box_top_m": box_top_m(setup),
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
        "layer_check_bottom_m": layer_check_bottom_m(setup),
        "top_m": g.top_m,
        "top_up_every": top_up_every,
        "settle_fill_chunks": max(math.ceil(fill_steps / top_up_every), 1),
        "settle_damp_steps": setup.settle_steps // 4,
        "settle_rest_steps": setup.settle_steps - fill_steps - setup.settle_steps // 4,
        "settle_drag_n_s_per_m": setup.element_mass_kg(setup.element_radius_m) / SETTLE_DRAG_TIME_S,
        "settle_extensions": SETTLE_EXTENSIONS,
        "settle_ke_tolerance": KE_TOLERANCE,
        "thermo_every": 10 * max(setup.settle_steps // 200, 10),
        "average_count": max(setup.settle_steps // 200, 10),
        "event_steps": setup.event_steps,
        "sample_every_steps": setup.event_steps * setup.sample_every_events,
        "energy_every_steps": setup.energy_every_steps,
        "energy_pair_keywords": Identifiers(PAIR_KEYWORDS),
        "energy_wall_keywords": Identifiers(WALL_KEYWORDS),
        "energy_atom_columns": Identifiers(ATOM_COLUMNS),
        "energy_pair_columns": Identifiers(energy_columns("pgl", PAIR_COLUMNS)),
        "energy_wall_columns": Identifiers(energy_columns("wgl", WALL_COLUMNS)),
        "max_events": setup.max_events(),
        "hang_up_idle_events": setup.hang_up_idle_events(),
        "draw_months": setup.draw_months,
        "extraction_bottom_m": -r_large,
        "extraction_top_m": setup.extraction_height_m,
        "zones": Records(
            tuple(
                {"k": z.index, "x0": z.x0, "x1": z.x1, "y0": z.y0, "y1": z.y1, "segments": len(segments)}
                for z, segments in zip(zones, plan_segments, strict=True)
            )
        ),
        "segments": Records(
            tuple(row | {"k": k} for k, segments in enumerate(plan_segments) for row in segments)
        ),
        "sector_segments": Records(sector),
        "sector_segment_count": len(sector),
    }
    values.update({name: DeckPath(path) for name, path in files.items()})
    return values
