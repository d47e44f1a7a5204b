"""JKMRC t10 models: t10(E) of paper eq. (2) and the Shi–Kojovic (2007) size effect.

t10 and A are in % (the JK convention) and named ``*_pct``. Specific energies are J/kg inside; b is
in t/kWh and converted here (``energy.J_PER_KG_PER_KWH_PER_T``). A, b (and M) may be NumPy arrays,
checked elementwise and broadcast with the energy by NumPy rules.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.energy import kwh_per_t_from_j_per_kg
from cavefrag.core import checks


def _specific_energy(values: ArrayLike) -> NDArray[np.float64]:
    """Specific energies (J/kg) as an array: NaN and negative values refused, +inf allowed (t10 → A)."""
    energy = np.asarray(values, dtype=float)
    bad = np.isnan(energy) | (energy < 0.0)
    if np.any(bad):
        raise ValueError(f"specific energy must be ≥ 0 J/kg, got {float(energy[bad].flat[0])!r}")
    return energy


def t10_jk_pct(
    specific_energy_j_per_kg: ArrayLike,
    a_pct: float | NDArray[np.float64],
    b_t_per_kwh: float | NDArray[np.float64],
) -> NDArray[np.float64]:
    """Eq. (2): t10 = A (1 − exp(−b·Ecs)) with Ecs in kWh/t (converted from J/kg here).

    A and b may be arrays (checked elementwise); they broadcast with the energy (NumPy rules).
    """
    a_pct, b_t_per_kwh = check_ab(a_pct, b_t_per_kwh)
    energy = _specific_energy(specific_energy_j_per_kg)
    ecs = kwh_per_t_from_j_per_kg(energy)
    return a_pct * -np.expm1(-b_t_per_kwh * ecs)


def t10_shi_kojovic_pct(
    specific_energy_j_per_kg: ArrayLike,
    size_m: ArrayLike,
    m_pct: float | NDArray[np.float64],
    f_mat_kg_per_j_m: float,
    e_min_j_per_kg: float = 0.0,
    impacts: float = 1.0,
) -> NDArray[np.float64]:
    """Shi & Kojovic (2007): t10 = M {1 − exp[−f_mat · x · k · (Ecs − E_min)]}, SI units.

    x is the particle size (m), Ecs and E_min in J/kg, f_mat in kg/(J·m), k the number of impacts.
    Energies below E_min give no breakage. With k = 1 and E_min = 0 this is eq. (2) with
    b [t/kWh] = 3600 · f_mat · x. M may be an array (broadcast with the energy and size).
    """
    m_pct, f_mat_kg_per_j_m = check_ab(m_pct, f_mat_kg_per_j_m)
    checks.non_negative("e_min_j_per_kg", e_min_j_per_kg)
    excess = np.maximum(_specific_energy(specific_energy_j_per_kg) - e_min_j_per_kg, 0.0)
    return m_pct * -np.expm1(-f_mat_kg_per_j_m * np.asarray(size_m, dtype=float) * impacts * excess)


def check_ab(a_pct: Any, b: Any) -> tuple[Any, Any]:
    """A in (0, 100] % and b > 0 (or f_mat), each a number or an array checked elementwise; the
    arrays come back as read-only float arrays, scalars as given."""
    a_checked = checks.number_or_array("A (t10 limit, %)", a_pct, low=0.0, high=100.0, low_open=True)
    b_checked = checks.number_or_array("b", b, low=0.0, low_open=True)
    return (
        a_checked if isinstance(a_checked, np.ndarray) else a_pct,
        b_checked if isinstance(b_checked, np.ndarray) else b,
    )


__all__ = ["check_ab", "t10_jk_pct", "t10_shi_kojovic_pct"]
