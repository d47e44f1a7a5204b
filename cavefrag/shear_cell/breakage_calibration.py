"""ξ_B through the cave's own energy measure and breakage function (paper §3.3 and eq. 6).

In the cave, eq. (6) gives each element the shear energy ξ·w (J/kg), w being the frictional slip work
per kilogram measured at its contacts in the DEM, and one JK breakage event (eq. 2 with the t-family,
under the low-energy appearance convention) turns that energy into a product
(:func:`cavefrag.hybrid.products.broken_products`). The shear cell calibrates ξ in exactly that way:

* each DEM sample particle p has its cumulative specific slip work w_p(Γ) = Σ_{j≤k} W[j, p]/m_p (J/kg);
* a parent from the laboratory's feed class [largest sieve, top size), broken once at ξ·w_p(Γ) by the
  laboratory material's A, b and t-family, keeps the fraction R(ξ·w_p) on the largest sieve
  (:func:`retained_on_largest_sieve`, the cave's :func:`cavefrag.comminution.breakage.impact_breakage`);
* the mass-weighted mean ⟨R⟩(Γ) is the DEM's equivalent of the fraction retained on the 2 800 μm sieve
  in Bridgwater et al.'s (2003) extrudate 'C' test, and eq. (4)'s exponential fit gives its decay rate
  k(ξ) per unit strain;
* ξ_B solves k(ξ_B) = α_B, the laboratory's decay rate.

Why this ξ_B does not scale with K_n: under a servo-held σ_N the slip work is μ|F_n| × slip distance,
F_n is set by the stress and the slip distance per unit strain by the geometry, so w per unit strain is
nearly independent of the contact stiffness. Law (3)'s ω̂ is normalised by E = K_n R² instead, which
makes its ξ_B proportional to K_n (:mod:`cavefrag.shear_cell.attrition`).

For small decays ⟨R⟩ is linear in ξ, so what the laboratory curve identifies is ξ × the material's
sensitivity −dR/dE at E = 0 (≈ A·b for the t10 part): ξ_B carries over to the cave only as far as the
laboratory material's A and b are known (``attrition.lab_material``, with its ``source``).

Units: SI; specific energies J/kg (converted to kWh/t inside eq. 2 only); rates per unit shear strain.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.psd import SizeGrid
from cavefrag.core import checks
from cavefrag.shear_cell.exponential_fit import ExponentialFit, fit_exponential

LAB_SOURCES = ("assumed", "measured")
"""Values of ``attrition.lab_material.source``: whether A and b were measured on the lab material."""

XI_SEARCH = (1.0e-6, 1.0e3)
"""Bracket of the ξ_B search (-). ξ_B > 1 is reported (the lab attrition needs more than all the slip
work) and refused by the cave; no root inside the bracket is reported as unreachable."""

RELATIVE_STEP = 1.0e-3
"""Relative step in ξ of the central difference for d ln k/d ln ξ (error propagation)."""

REACHED, UNREACHABLE = "ok", "unreachable"


@dataclass(frozen=True)
class LabMaterial:
    """The laboratory material's breakage: its A, b and t-family, and the sieves of its test.

    ``breakage`` is the material's :class:`OreBreakage` (eq. 2 and the t-family); the mono-sized feed
    lies in [``largest_sieve_m``, ``top_size_m``) and its representative size is their geometric mean,
    as for every size class (:class:`cavefrag.comminution.psd.SizeGrid`). ``source`` is one of
    :data:`LAB_SOURCES`.
    """

    breakage: OreBreakage
    top_size_m: float
    largest_sieve_m: float
    source: str

    def __post_init__(self) -> None:
        top = checks.positive("attrition.lab_material.top_size_m", self.top_size_m)
        sieve = checks.positive("attrition.lab_material.largest_sieve_m", self.largest_sieve_m)
        if not sieve < top:
            raise ValueError(
                f"attrition.lab_material: largest_sieve_m ({sieve!r} m) must be below top_size_m ({top!r} m)"
            )
        if self.source not in LAB_SOURCES:
            raise ValueError(
                f"attrition.lab_material.source must be one of {LAB_SOURCES}, got {self.source!r}"
            )

    @classmethod
    def from_config(cls, lab_material: Mapping[str, Any], ore: Mapping[str, Any]) -> LabMaterial:
        """From the validated ``attrition.lab_material`` section; the t-family and appearance
        conventions are the ore's (``ore``), A and b the lab material's own."""
        breakage = OreBreakage.from_config(
            {
                "a_pct": lab_material["a_pct"],
                "b_t_per_kwh": lab_material["b_t_per_kwh"],
                "t_family": ore["t_family"],
                "appearance": ore.get("appearance", {}),
            }
        )
        return cls(
            breakage,
            float(lab_material["top_size_m"]),
            float(lab_material["largest_sieve_m"]),
            str(lab_material["source"]),
        )

    @property
    def grid(self) -> SizeGrid:
        """Two classes: the feed [largest sieve, top size) and everything passing the largest sieve."""
        return SizeGrid(np.array([self.top_size_m, self.largest_sieve_m]))

    def record(self) -> dict[str, Any]:
        """What the calibration used, for ``xi_b.json``."""
        return {
            "a_pct": float(self.breakage.a_pct),
            "b_t_per_kwh": float(self.breakage.b_t_per_kwh),
            "top_size_m": self.top_size_m,
            "largest_sieve_m": self.largest_sieve_m,
            "source": self.source,
        }


def retained_on_largest_sieve(
    specific_energy_j_per_kg: ArrayLike, material: LabMaterial
) -> NDArray[np.float64]:
    """Fraction of a feed-class parent still on the largest sieve after one breakage event at the given
    specific energy (J/kg): the cave's JK event (eq. 2) under the low-energy appearance convention."""
    energy = np.asarray(specific_energy_j_per_kg, dtype=float)
    feed = np.zeros((*energy.shape, 2))
    feed[..., 0] = 1.0
    product = impact_breakage(material.grid, feed, energy, material.breakage)
    return product[..., 0]


def cumulative_specific_work(slip_work_j: ArrayLike, mass_kg: ArrayLike) -> NDArray[np.float64]:
    """(S, P) cumulative slip work per kilogram of each particle, Σ_{j≤k} W[j, p]/m_p (J/kg)."""
    work = np.asarray(slip_work_j, dtype=float)
    mass = np.asarray(mass_kg, dtype=float)
    if work.ndim != 2 or mass.shape != (work.shape[1],):
        raise ValueError(f"slip_work_j (S, P) and mass_kg (P,) do not match: {work.shape} and {mass.shape}")
    if not np.all(np.isfinite(work)) or np.any(work < 0.0):
        raise ValueError("slip_work_j must be finite and ≥ 0 J")
    if not np.all(np.isfinite(mass)) or np.any(mass <= 0.0):
        raise ValueError("mass_kg must be finite and > 0 kg")
    return np.cumsum(work, axis=0) / mass


def mean_retained(
    specific_work_j_per_kg: ArrayLike, mass_kg: ArrayLike, xi: float, material: LabMaterial
) -> NDArray[np.float64]:
    """⟨R⟩ at Γ_0 and after each sample, shape (S+1,): the mass-weighted mean over particles of the
    fraction retained on the largest sieve at specific energy ξ·w_p (row 0 = 1, no work yet)."""
    work = np.asarray(specific_work_j_per_kg, dtype=float)
    mass = np.asarray(mass_kg, dtype=float)
    retained = retained_on_largest_sieve(checks.non_negative("xi", xi) * work, material)
    return np.concatenate([[1.0], retained @ (mass / mass.sum())])


def decay_fit(
    strain: ArrayLike,
    specific_work_j_per_kg: ArrayLike,
    mass_kg: ArrayLike,
    xi: float,
    material: LabMaterial,
    initial_strain: float = 0.0,
) -> ExponentialFit:
    """Eq. (4) fitted to ⟨R⟩(Γ) at efficiency ξ; ``.rate`` is k(ξ) per unit strain."""
    gamma = np.concatenate([[float(initial_strain)], np.asarray(strain, dtype=float)])
    return fit_exponential(gamma, mean_retained(specific_work_j_per_kg, mass_kg, xi, material))


@dataclass(frozen=True)
class BreakageCalibration:
    """ξ_B such that the DEM's ⟨R⟩(Γ) decays at the laboratory's α_B (:func:`calibrate_xi`).

    ``xi_b_se``: first-order error from α_B's and the fitted rate's standard errors, divided by the
    elasticity d ln k/d ln ξ at ξ_B (1 in the linear regime). ``specific_work_per_strain_j_per_kg``:
    slope through the origin of the mass-weighted mean cumulative specific slip work against Γ.
    ``sensitivity_kg_per_j``: −dR/dE at E = 0, the material's breakage per J/kg for small energies.
    ``linear_xi_b``: α_B/(sensitivity × work per strain), the small-decay closed form. ``flag`` is
    ``ok`` or ``unreachable`` (no ξ in :data:`XI_SEARCH` decays fast enough; ξ_B is then NaN).
    """

    xi_b: float
    xi_b_se: float
    alpha_b: float
    alpha_b_se: float
    fit: ExponentialFit | None
    elasticity: float
    specific_work_per_strain_j_per_kg: float
    sensitivity_kg_per_j: float
    linear_xi_b: float
    flag: str

    def record(self) -> dict[str, Any]:
        """The numbers for ``xi_b.json``."""
        fit = self.fit
        return {
            "xi_b": self.xi_b,
            "xi_b_se": self.xi_b_se,
            "alpha_b_per_strain": self.alpha_b,
            "alpha_b_se": self.alpha_b_se,
            "rate_at_xi_b": fit.rate if fit else float("nan"),
            "rate_se_at_xi_b": fit.rate_se if fit else float("nan"),
            "r2_at_xi_b": fit.r2 if fit else float("nan"),
            "elasticity_dlnk_dlnxi": self.elasticity,
            "specific_slip_work_per_strain_j_per_kg": self.specific_work_per_strain_j_per_kg,
            "sensitivity_kg_per_j": self.sensitivity_kg_per_j,
            "linear_xi_b": self.linear_xi_b,
            "flag": self.flag,
        }


def specific_work_per_strain(
    strain: ArrayLike, specific_work_j_per_kg: ArrayLike, mass_kg: ArrayLike
) -> float:
    """Slope through the origin of the mass-weighted mean cumulative specific slip work (J/kg) against
    the strain increment since Γ_0 = 0: Σ Γ_k C_k / Σ Γ_k²."""
    gamma = np.asarray(strain, dtype=float)
    mass = np.asarray(mass_kg, dtype=float)
    mean_work = np.asarray(specific_work_j_per_kg, dtype=float) @ (mass / mass.sum())
    return float(np.dot(gamma, mean_work) / np.dot(gamma, gamma))


def sensitivity(material: LabMaterial, energy_step_j_per_kg: float = 1.0e-3) -> float:
    """−dR/dE at E = 0 (kg/J): the fraction of the feed class lost per J/kg of small energies
    (one-sided difference at a step where R is linear to ~1e-9)."""
    step = checks.positive("energy_step_j_per_kg", energy_step_j_per_kg)
    return float((1.0 - retained_on_largest_sieve(step, material)) / step)


def calibrate_xi(
    strain: ArrayLike,
    slip_work_j: ArrayLike,
    mass_kg: ArrayLike,
    lab_fit: ExponentialFit,
    material: LabMaterial,
) -> BreakageCalibration:
    """ξ_B with k(ξ_B) = α_B (``lab_fit.rate``) for one shear run (S samples at ``strain``, P particles).

    k(ξ) grows with ξ (linearly for small decays, slower as eq. 2 saturates at A); the root is found in
    ln ξ over :data:`XI_SEARCH` by Brent's method to a relative tolerance of 1e-10.
    """
    gamma = np.asarray(strain, dtype=float)
    work = cumulative_specific_work(slip_work_j, mass_kg)
    if gamma.shape != (work.shape[0],):
        raise ValueError(f"strain must have one value per sample ({work.shape[0]}), got shape {gamma.shape}")
    alpha = checks.positive("alpha_b (the laboratory decay rate)", lab_fit.rate)
    alpha_se = float(lab_fit.rate_se)
    per_strain = specific_work_per_strain(gamma, work, mass_kg)
    slope = sensitivity(material)
    linear = alpha / (slope * per_strain) if slope > 0.0 and per_strain > 0.0 else math.inf

    def log_rate_excess(log_xi: float) -> float:
        kept = mean_retained(work, mass_kg, math.exp(log_xi), material)
        if np.count_nonzero(kept > 0.0) < 2:  # all broken through the sieve after one sample
            return math.inf
        rate = fit_exponential(np.concatenate([[0.0], gamma]), kept).rate
        return math.log(rate / alpha) if rate > 0.0 else -math.inf

    low, high = (math.log(v) for v in XI_SEARCH)
    if not log_rate_excess(high) >= 0.0 or log_rate_excess(low) > 0.0:
        nan = float("nan")
        return BreakageCalibration(
            nan, nan, alpha, alpha_se, None, nan, per_strain, slope, linear, UNREACHABLE
        )
    xi = math.exp(brentq(log_rate_excess, low, high, xtol=1e-12, rtol=1e-10))
    fit = decay_fit(gamma, work, mass_kg, xi, material)
    up, down = (
        decay_fit(gamma, work, mass_kg, xi * f, material).rate for f in (1 + RELATIVE_STEP, 1 - RELATIVE_STEP)
    )
    elasticity = math.log(up / down) / math.log((1 + RELATIVE_STEP) / (1 - RELATIVE_STEP))
    relative = math.hypot(alpha_se / alpha, fit.rate_se / fit.rate)
    return BreakageCalibration(
        xi, xi * relative / elasticity, alpha, alpha_se, fit, elasticity, per_strain, slope, linear, REACHED
    )
