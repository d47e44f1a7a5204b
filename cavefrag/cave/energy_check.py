"""The bound every cave shear-energy estimate must respect: the potential energy the draw releases.

No frictional dissipation in the sector can exceed the work gravity does on the moving rock. This module
compares the continuum estimate of the shear work of each tracked element, ∫p dΓ × V_bulk (the
``stress_gamma_pa`` of :mod:`cavefrag.cave.histories`, V_bulk = (4/3)πR³/φ the element's share of the
bulk volume), with the gravity release m g (z_first − z_last) over the same samples. The ratio is
written into ``histories.json`` (``energy_bound``); a ratio above 1 means the estimate books more shear
work than the draw can pay for.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from cavefrag.core.constants import STANDARD_GRAVITY_M_S2


def shear_work_against_gravity(
    table: Mapping[str, np.ndarray], solid_fraction: float, drawn: np.ndarray | None = None
) -> dict[str, float]:
    """Sums (J) over all tracked elements and means (J/kg) over ``drawn`` (a boolean mask of the table
    rows, default all): gravity release, continuum shear work, the slip work measured at the contacts
    (``slip_work_j``, if the table has it) and their ratios."""
    mass = np.asarray(table["mass_kg"], dtype=float)
    drop = table["first_position_m"][:, 2] - table["last_position_m"][:, 2]
    gravity = mass * STANDARD_GRAVITY_M_S2 * drop
    volume = 4.0 / 3.0 * math.pi * np.asarray(table["radius_m"], dtype=float) ** 3 / solid_fraction
    work = np.asarray(table["stress_gamma_pa"], dtype=float) * volume
    rows = np.ones(mass.size, dtype=bool) if drawn is None else np.asarray(drawn, dtype=bool)
    total_gravity = float(gravity.sum())
    slip = np.asarray(table["slip_work_j"], dtype=float) if "slip_work_j" in table else np.zeros(mass.size)
    return {
        "measured_slip_work_j": float(slip.sum()),
        "measured_slip_over_gravity": float(slip.sum() / total_gravity) if total_gravity > 0 else math.nan,
        "continuum_over_measured_slip": float(work.sum() / slip.sum()) if slip.sum() > 0 else math.nan,
        "drawn_measured_slip_work_j_per_kg": float(slip[rows].sum() / mass[rows].sum()),
        "gravity_release_j": total_gravity,
        "continuum_shear_work_j": float(work.sum()),
        "continuum_over_gravity": float(work.sum() / total_gravity) if total_gravity > 0 else math.nan,
        "drawn_gravity_release_j_per_kg": float(gravity[rows].sum() / mass[rows].sum()),
        "drawn_continuum_shear_work_j_per_kg": float(work[rows].sum() / mass[rows].sum()),
    }
