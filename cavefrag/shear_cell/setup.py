"""Shear-cell setup (paper §3, docs/design.md §6): validated parameters, critical times and deck values.

Geometry: Bridgwater's annular cell unrolled into a periodic box (x shear, y periodic), a frozen
bottom plate and a servo-loaded top plate of glued spheres moving at constant speed V in x. Shear
strain Γ = plate travel / gap, the gap h measured between the plates' sphere surfaces.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from cavefrag.liggghts.contact import CONTACT_MODELS, ContactLaw
from cavefrag.liggghts.decks import Choice, DeckPath, Identifiers, SlotValue
from cavefrag.liggghts.timestep import (
    DECK_CHECK_SLACK,
    check_timestep,
    damping_ratio,
    linear_contact_time_s,
    rayleigh_time_s,
)

TEMPLATE = "shear_cell.in"
SAMPLE_TYPE, PLATE_TYPE = 1, 2
ATOM_COLUMNS = (
    *("id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"),
    *("omegax", "omegay", "omegaz", "tqx", "tqy", "tqz", "v_frozen"),
)
"""Columns of the binary atom dump, written into the deck from this tuple (a binary dump has no
header). Forces and torques rebuild the half-step velocities of the force step (docs/design.md §6);
``v_frozen`` is 1 for the frozen bottom plate (``gmask(bottom)``), which LIGGGHTS treats as
infinitely heavy, and 0 for the moved top plate and the sample."""

PGL_LAYOUT = (
    *(("pos", 6), ("vel", 6), ("id", 3), ("force", 3), ("force_normal", 3), ("force_tangential", 3)),
    *(("torque", 3), ("torque_normal", 3), ("torque_tangential", 3), ("history", 3), ("contactArea", 1)),
    *(("delta", 1), ("contactPoint", 3), ("ms_id", 2), ("heatFlux", 1)),
)
"""compute pair/gran/local: its columns come in this fixed order whatever order the keywords are
listed in (``compute_pair_gran_local.cpp``, docs/design.md §5), each keyword with its width; ``history``
holds the 3 values of ``tangential history`` (the pair style here adds none)."""
PGL_KEYWORDS = ("id", "history", "delta")
"""Keywords of the shear deck's ``compute pgl``."""
CONTACT_COLUMNS = ("id1", "id2", "periodic", "hx", "hy", "hz", "delta")
"""The values of the ``PGL_KEYWORDS`` columns in order: ids, periodic-ghost flag, tangential history
of particle 1 relative to 2 (m), overlap (m)."""


def pgl_column_names(keywords: tuple[str, ...] = PGL_KEYWORDS) -> tuple[str, ...]:
    """The ``c_pgl[k]`` names of the columns that ``compute pgl … <keywords>`` produces, in order."""
    unknown = set(keywords) - {name for name, _ in PGL_LAYOUT}
    if unknown:
        raise ValueError(f"unknown compute pair/gran/local keywords {sorted(unknown)}")
    count = sum(width for name, width in PGL_LAYOUT if name in keywords)
    return tuple(f"c_pgl[{k}]" for k in range(1, count + 1))


CONTACT_DUMP_COLUMNS = pgl_column_names()
"""Columns of the contact dump (``dump local``, text with a header naming them)."""
if len(CONTACT_DUMP_COLUMNS) != len(CONTACT_COLUMNS):
    raise RuntimeError("CONTACT_COLUMNS do not match the compute pair/gran/local layout")


DEM_CONFIG_KEYS: dict[str, tuple[str, ...]] = {
    "shear_cell": (
        "contact_model",
        "kn_n_per_m",
        "kt_ratio",
        "restitution",
        "friction",
        "youngs_modulus_pa",
        "poisson_ratio",
        "density_kg_m3",
        "particle_radius_m",
        "radius_spread",
        "plate_radius_m",
        "length_x_m",
        "length_y_m",
        "particles",
        "plate_speed_m_s",
        "strain_target",
        "sample_every_steps",
        "servo_drag_n_s_per_m",
        "settle_steps",
        "ramp_steps",
        "hold_steps",
        "hold_extensions",
        "timestep_s",
        "seed",
        "ranks",
    ),
    "numerics": ("rayleigh_fraction", "timestep_fraction", "slip_tolerance", "compaction_tolerance"),
}
"""Whitelist of the config keys the shear-cell DEM runs read (and nothing else): the DEM rules get
exactly these as params and the DEM results directory is keyed by their hash, so an edit of any
other key (ξ lists, ore, circuit) never re-runs LIGGGHTS. The MPI ranks are keyed too: the fill
(``insert/pack``) and the floating-point sums change with the decomposition, so a run at one rank
count is never reused for another."""


def dem_params(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The DEM-relevant values of a validated config: ``{section: {key: value}}`` of DEM_CONFIG_KEYS."""
    return {section: {k: cfg[section][k] for k in keys} for section, keys in DEM_CONFIG_KEYS.items()}


@dataclass(frozen=True)
class ShearCellSetup:
    """Validated shear-cell parameters (SI). Build with :meth:`from_config`."""

    contact_model: str
    kn_n_per_m: float
    kt_n_per_m: float
    restitution: float
    friction: float
    youngs_modulus_pa: float
    poisson_ratio: float
    density_kg_m3: float
    particle_radius_m: float
    radius_spread: float
    plate_radius_m: float
    length_x_m: float
    length_y_m: float
    particles: int
    plate_speed_m_s: float
    strain_target: float
    sample_every_steps: int
    servo_drag_n_s_per_m: float
    settle_steps: int
    ramp_steps: int
    hold_steps: int
    hold_extensions: int
    timestep_s: float
    rayleigh_fraction: float
    seed: int
    slip_tolerance: float
    compaction_tolerance: float

    @classmethod
    def from_config(cls, dem: Mapping[str, Mapping[str, Any]]) -> ShearCellSetup:
        """From the DEM parameters of a validated config, as :func:`dem_params` selects them."""
        shear, numerics = dem["shear_cell"], dem["numerics"]
        fields = {k: shear[k] for k in cls.__dataclass_fields__ if k in shear and k != "timestep_s"}
        fields["kt_n_per_m"] = shear["kt_ratio"] * shear["kn_n_per_m"]
        fields["rayleigh_fraction"] = numerics["rayleigh_fraction"]
        fields["slip_tolerance"] = numerics["slip_tolerance"]
        fields["compaction_tolerance"] = numerics["compaction_tolerance"]
        provisional = cls(**fields, timestep_s=math.nan)  # the critical times do not depend on dt
        dt = shear.get("timestep_s") or numerics["timestep_fraction"] * min(
            provisional.time_limits_s().values()
        )
        setup = dataclasses.replace(provisional, timestep_s=float(dt))
        setup.check()
        return setup

    @property
    def contact_law(self) -> ContactLaw:
        """The sample's contact parameters, for the slip and energy estimators."""
        return ContactLaw(
            model=self.contact_model,
            kn_n_per_m=self.kn_n_per_m,
            kt_n_per_m=self.kt_n_per_m,
            youngs_modulus_pa=self.youngs_modulus_pa,
            poisson_ratio=self.poisson_ratio,
            restitution=self.restitution,
            gamman_per_s=self.gamman_per_s,
            gammat_per_s=self.gamman_per_s,  # the deck sets gammat = gamman
        )

    @property
    def radius_small_m(self) -> float:
        return self.particle_radius_m * (1.0 - self.radius_spread)

    @property
    def radius_large_m(self) -> float:
        return self.particle_radius_m * (1.0 + self.radius_spread)

    def particle_mass_kg(self, radius_m: float) -> float:
        return self.density_kg_m3 * 4.0 / 3.0 * math.pi * radius_m**3

    @property
    def gamman_per_s(self) -> float:
        """Normal damping γ_n (1/s, multiplied by m_eff in LIGGGHTS) giving the restitution for mean pairs."""
        m_eff = 0.5 * self.particle_mass_kg(self.particle_radius_m)
        return 2.0 * damping_ratio(self.restitution) * math.sqrt(self.kn_n_per_m / m_eff)

    def time_limits_s(self) -> dict[str, float]:
        """Critical time scales: the Rayleigh time (smallest particle) and, for the linear model,
        the contact duration of two smallest particles."""
        limits = {
            "Rayleigh time": rayleigh_time_s(
                self.radius_small_m, self.density_kg_m3, self.youngs_modulus_pa, self.poisson_ratio
            )
        }
        if self.contact_model == "hooke/stiffness":
            m_eff = 0.5 * self.particle_mass_kg(self.radius_small_m)
            limits["linear contact time"] = linear_contact_time_s(m_eff, self.kn_n_per_m, self.restitution)
        return limits

    def check(self) -> None:
        """Pre-run checks: the timestep against the critical times (refused with the largest allowed)."""
        if self.contact_model not in CONTACT_MODELS:
            raise ValueError(f"contact_model {self.contact_model!r} is not one of {CONTACT_MODELS}")
        check_timestep(self.timestep_s, self.time_limits_s(), self.rayleigh_fraction)

    def fill_height_m(self) -> float:
        """Height of the loose-fill region holding the requested particles at a packing fraction of 0.25."""
        mean_volume = 0.5 * sum(
            4.0 / 3.0 * math.pi * r**3 for r in (self.radius_small_m, self.radius_large_m)
        )
        return self.particles * mean_volume / (0.25 * self.length_x_m * self.length_y_m)

    def shear_steps(self, gap_m: float) -> int:
        """Steps to reach ``strain_target`` at the plate speed for a gap ``gap_m``."""
        return math.ceil(self.strain_target * gap_m / (self.plate_speed_m_s * self.timestep_s))


def deck_values(
    setup: ShearCellSetup, sigma_n_pa: float, files: Mapping[str, str], shear_steps: int = 0
) -> dict[str, SlotValue]:
    """Slot values of ``liggghts_inputs/shear_cell.in`` (numbers, fixed choices and safe paths only)."""
    plate_diameter = 2.0 * setup.plate_radius_m
    fill_bottom = plate_diameter + 0.5 * setup.radius_large_m
    fill_top = fill_bottom + setup.fill_height_m()
    values: dict[str, SlotValue] = {
        "contact_model": Choice(setup.contact_model, CONTACT_MODELS),
        "kn_n_per_m": setup.kn_n_per_m,
        "kt_n_per_m": setup.kt_n_per_m,
        "gamman_per_s": setup.gamman_per_s,
        "gammat_per_s": setup.gamman_per_s,
        "youngs_modulus_pa": setup.youngs_modulus_pa,
        "poisson_ratio": setup.poisson_ratio,
        "restitution": setup.restitution,
        "friction": setup.friction,
        "timestep_s": setup.timestep_s,
        "check_every": 1000,
        "rayleigh_fraction": setup.rayleigh_fraction * DECK_CHECK_SLACK,
        "length_x_m": setup.length_x_m,
        "length_y_m": setup.length_y_m,
        "height_m": fill_top + 4.0 * plate_diameter,
        "skin_m": 0.4 * setup.particle_radius_m,
        "plate_spacing_m": plate_diameter,
        "plate_diameter_m": plate_diameter,
        "plate_radius_m": setup.plate_radius_m,
        "density_kg_m3": setup.density_kg_m3,
        "gravity_m_s2": STANDARD_GRAVITY_M_S2,
        "radius_small_m": setup.radius_small_m,
        "radius_large_m": setup.radius_large_m,
        **dict(zip(SEED_SLOTS, distinct_primes(setup.seed, len(SEED_SLOTS)), strict=True)),
        "fill_bottom_m": fill_bottom,
        "fill_top_m": fill_top,
        "particles": setup.particles,
        "thermo_every": min(2000, max(shear_steps // 20, 100)) if shear_steps else 2000,  # progress
        "settle_steps": setup.settle_steps,
        "ramp_steps": setup.ramp_steps,
        "hold_steps": setup.hold_steps,
        "sigma_n_pa": float(sigma_n_pa),
        "servo_drag_n_s_per_m": setup.servo_drag_n_s_per_m,
        "average_every": setup.sample_every_steps,
        "plate_speed_m_s": setup.plate_speed_m_s,
        "sample_every": setup.sample_every_steps,
        "shear_steps": shear_steps,
        "pgl_keywords": Identifiers(PGL_KEYWORDS),
        "atom_dump_columns": Identifiers(ATOM_COLUMNS),
        "contact_dump_columns": Identifiers(CONTACT_DUMP_COLUMNS),
    }
    values.update({name: DeckPath(path) for name, path in files.items()})
    return values


SEED_SLOTS = ("seed_small", "seed_large", "seed_distribution", "seed_insert")


def distinct_primes(start: int, count: int) -> list[int]:
    """The ``count`` smallest primes above max(start, 10000): LIGGGHTS wants distinct prime seeds."""
    primes: list[int] = []
    candidate = max(int(start), 10000) + 1
    while len(primes) < count:
        if all(candidate % d for d in range(2, math.isqrt(candidate) + 1)):
            primes.append(candidate)
        candidate += 1
    return primes


COMPACT_FILES = {"restart_file": "compacted.restart", "stress_file": "compact_stress.txt"}


def hold_files(extension: int) -> dict[str, str]:
    """Files of the ``extension``-th extra hold of the compaction (it rewrites the restart)."""
    return {"restart_file": "compacted.restart", "stress_file": f"compact_stress_hold{extension}.txt"}


SHEAR_FILES = {
    "restart_file": "compacted.restart",
    "stress_file": "shear_stress.txt",
    "energy_file": "shear_energy.txt",
    "atoms_dump": "post/atoms.bin",
    "contacts_dump": "post/contacts.local",
}
