"""JKMRC impact breakage of an ore: its parameters (:class:`OreBreakage`) and one impact event on PSDs.

t10 comes from eq. (2) of the paper or the Shi–Kojovic size effect (:mod:`cavefrag.comminution.t10`),
the product curve from the t-family (:mod:`cavefrag.comminution.t_family`) under an appearance
convention (:mod:`cavefrag.comminution.appearance`). Percentages: t10, A and the t-family table are
in % (the JK convention) and named ``*_pct``. Specific energies are J/kg inside; b is in t/kWh.

Batches: A, b and the t-family ``scale`` may be NumPy arrays (one value per sampled parameter set,
:meth:`OreBreakage.with_values`); they broadcast to the leading shape ``(...)`` of the ``(..., n)``
arrays processed, and every element of a batch gets the same numbers, bit for bit, as a call with
that element's scalar parameters.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.appearance import Appearance, check_convention, passing_by_sieve
from cavefrag.comminution.batch import flat_parameter
from cavefrag.comminution.psd import SizeGrid, retained_from_passing
from cavefrag.comminution.t10 import check_ab, t10_jk_pct, t10_shi_kojovic_pct
from cavefrag.comminution.t_family import T_FAMILY_N, TFamily
from cavefrag.core.constants import ELEMENT_CHUNK


@dataclass(frozen=True)
class OreBreakage:
    """An ore's impact-breakage parameters: JK A (%), b (t/kWh), t-family, optional Shi–Kojovic size effect.

    With ``f_mat_kg_per_j_m`` set, t10 depends on the parent size (Shi & Kojovic 2007) with M = A;
    otherwise eq. (2) applies to every size.

    A, b and ``t_family.scale`` may be arrays (a batch of sampled parameter sets, built with
    :meth:`with_values`), checked elementwise; they must broadcast together and, in
    :func:`impact_breakage`, to the leading shape of the PSDs broken.
    """

    a_pct: float | NDArray[np.float64]
    b_t_per_kwh: float | NDArray[np.float64]
    t_family: TFamily
    f_mat_kg_per_j_m: float | None = None
    e_min_j_per_kg: float = 0.0
    appearance: Appearance = Appearance()

    def __post_init__(self) -> None:
        a, b = check_ab(self.a_pct, self.b_t_per_kwh)
        for key, value in (("a_pct", a), ("b_t_per_kwh", b)):
            if isinstance(value, np.ndarray):  # scalars are kept as given
                object.__setattr__(self, key, value)
        try:
            np.broadcast_shapes(np.shape(a), np.shape(b), np.shape(self.t_family.scale))
        except ValueError:
            raise ValueError(
                f"ore parameter arrays do not broadcast together: a_pct {np.shape(a)}, "
                f"b_t_per_kwh {np.shape(b)}, t_family.scale {np.shape(self.t_family.scale)}"
            ) from None

    def with_values(
        self,
        *,
        a_pct: float | NDArray[np.float64] | None = None,
        b_t_per_kwh: float | NDArray[np.float64] | None = None,
        t_family_scale: float | NDArray[np.float64] | None = None,
    ) -> OreBreakage:
        """A copy with A (%), b (t/kWh) and/or the t-family scale replaced (``None``: kept).

        Values may be floats or arrays (e.g. shape (S,) for S sampled parameter sets): this is how a
        batch ore is made for :func:`impact_breakage` and the handling-circuit devices.
        """
        changes: dict[str, Any] = {}
        if a_pct is not None:
            changes["a_pct"] = a_pct
        if b_t_per_kwh is not None:
            changes["b_t_per_kwh"] = b_t_per_kwh
        if t_family_scale is not None:
            changes["t_family"] = dataclasses.replace(self.t_family, scale=t_family_scale)
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_config(cls, ore: Mapping[str, Any]) -> OreBreakage:
        """From the validated ``ore`` section (A, b, t-family table, size effect, appearance conventions)."""
        table = ore["t_family"]
        t_family = TFamily(
            np.asarray(table["t10"], float),
            {n: np.asarray(table[f"t{n}"], float) for n in T_FAMILY_N},
            scale=table.get("scale", 1.0),
        )
        size_effect = ore.get("size_effect", {})
        shi_kojovic = size_effect.get("model", "none") == "shi_kojovic"
        return cls(
            a_pct=ore["a_pct"],
            b_t_per_kwh=ore["b_t_per_kwh"],
            t_family=t_family,
            f_mat_kg_per_j_m=size_effect["f_mat_kg_per_j_m"] if shi_kojovic else None,
            e_min_j_per_kg=size_effect.get("e_min_j_per_kg", 0.0),
            appearance=Appearance(**ore.get("appearance", {})),
        )

    def t10_pct(self, specific_energy_j_per_kg: ArrayLike, size_m: ArrayLike) -> NDArray[np.float64]:
        """t10 (%) for the given specific energy (J/kg) and parent size (m), broadcast together (and
        with array A, b by NumPy rules)."""
        energy = np.asarray(specific_energy_j_per_kg, dtype=float)
        if self.f_mat_kg_per_j_m is None:
            return np.broadcast_to(
                t10_jk_pct(energy, self.a_pct, self.b_t_per_kwh),
                np.broadcast_shapes(
                    energy.shape, np.shape(size_m), np.shape(self.a_pct), np.shape(self.b_t_per_kwh)
                ),
            ).copy()
        return t10_shi_kojovic_pct(energy, size_m, self.a_pct, self.f_mat_kg_per_j_m, self.e_min_j_per_kg)


def impact_breakage(
    grid: SizeGrid,
    retained: ArrayLike,
    specific_energy_j_per_kg: ArrayLike,
    ore: OreBreakage,
    *,
    convention: str | None = None,
) -> NDArray[np.float64]:
    """Break every element's PSD once with its own specific energy (J/kg), vectorised in chunks.

    ``retained`` is (..., n), ``specific_energy_j_per_kg`` broadcasts to the leading shape (...),
    and so do the ore's A, b and t-family scale when they are arrays (a batch of parameter sets):
    each element breaks with its own energy, A, b and scale. Each parent class gets t10 from the ore
    at that energy and its representative size (eq. 2, Napier-Munn et al. 1996; or Shi–Kojovic with
    M = A). ``convention`` defaults to the ore's ``appearance.low_energy``.
    """
    convention = ore.appearance.low_energy if convention is None else check_convention(convention)
    psd = np.asarray(retained, dtype=float)
    lead = psd.shape[:-1]
    energy = np.broadcast_to(np.asarray(specific_energy_j_per_kg, dtype=float), lead)
    flat_psd = psd.reshape(-1, grid.n)
    flat_energy = energy.reshape(-1)
    params = [
        flat_parameter(name, value, lead)
        for name, value in (
            ("a_pct", ore.a_pct),
            ("b_t_per_kwh", ore.b_t_per_kwh),
            ("t_family.scale", ore.t_family.scale),
        )
    ]
    out = np.empty_like(flat_psd)
    for start in range(0, flat_psd.shape[0], ELEMENT_CHUNK):
        stop = start + ELEMENT_CHUNK
        a, b, scale = (p[start:stop] if isinstance(p, np.ndarray) else p for p in params)
        knots = _parent_knots_pct(grid, ore, flat_energy[start:stop], a, b, scale) / 100.0
        cum = passing_by_sieve(grid, knots, convention)  # C[i, j, e]
        out[start:stop] = retained_from_passing(_matvec(cum, flat_psd[start:stop].T).T)
    return out.reshape(psd.shape)


def _parent_knots_pct(
    grid: SizeGrid,
    ore: OreBreakage,
    energy_j_per_kg: NDArray[np.float64],
    a_pct: Any,
    b_t_per_kwh: Any,
    scale: Any,
) -> NDArray[np.float64]:
    """t-family knots (%) of each element's parents, (e, 1, 7) without the size effect (eq. 2 gives every
    class the same t10, so one set per element), (e, n, 7) with Shi–Kojovic (t10 per parent size).
    ``a_pct``, ``b_t_per_kwh`` and ``scale`` are the ore's scalars or one value per element (e,)."""
    if ore.f_mat_kg_per_j_m is None:
        t10 = t10_jk_pct(energy_j_per_kg, a_pct, b_t_per_kwh)[:, None]
    else:
        m_pct = a_pct[:, None] if isinstance(a_pct, np.ndarray) else a_pct
        t10 = t10_shi_kojovic_pct(
            energy_j_per_kg[:, None],
            grid.representative_m[None, :],
            m_pct,
            ore.f_mat_kg_per_j_m,
            ore.e_min_j_per_kg,
        )
    return ore.t_family._knots(t10, scale)


def _matvec(cum: NDArray[np.float64], feed: NDArray[np.float64]) -> NDArray[np.float64]:
    """Passing P[i, e] = Σ_j C[i, j, e] f[j, e]: the feed's own passing (C = 1 for i ≤ j) plus each
    parent's product below its class, added in class order, so each element's result is the same bit
    for bit however many elements are computed together."""
    total = np.flip(np.cumsum(np.flip(feed, axis=0), axis=0), axis=0)
    for j in range(feed.shape[0] - 1):
        total[j + 1 :] += cum[j + 1 :, j, :] * feed[j]
    return total


__all__ = ["OreBreakage", "impact_breakage"]
