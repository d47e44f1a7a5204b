"""Microphysical attrition law of the shear cell (paper §3, eqs. 3 and 4); lab side in ``lab``.

The DEM shear cell (run elsewhere, docs/design.md §6) yields, for samples k = 1..S and sample particles
p = 1..P,

* ``slip_work_j[k, p]``: frictional slip work W (J) received by particle p during sample interval k,
* ``strain[k]``: the shear strain Γ = plate travel / gap at the end of interval k,
* the particle radii R_p (m), masses m_p (kg) and the linear normal contact stiffness K_n (N/m).

Because the attritable mass does not feed back into the DEM, law (3) is applied in post-processing and one
DEM run serves every ξ:

    M[k, p] = exp(−ξ · Σ_{j≤k} W[j, p] / E_p),      M[0, p] = 1 at Γ = Γ_0 (normally 0).

Eq. (3) is the product of the per-contact, per-step factors exp(−ξ W_ic/E_i); since it is a product of
exponentials, only the cumulative slip work of each particle matters, not how it is split in time.

Energy scale. The paper writes E_i = K_n R_i, which has units of force (N), not energy. The default here is
the dimensionally consistent E_i = K_n R_i² (J), with the paper's literal form available as ``"kn_r"``.
ξ and E_i only enter as ξ/E_i, so what the data identify is the attrition per unit slip work; ξ_B therefore
depends on K_n (and on the normalisation). Every result records the normalisation it used, and the
normalisation-free rate (attrition per joule of slip work, :func:`attrition_per_joule`) is provided too.

Units: SI throughout; strain is dimensionless; decay rates are per unit shear strain.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import OptimizeWarning

from cavefrag.core import checks
from cavefrag.shear_cell.exponential_fit import ExponentialFit, fit_exponential

NORMALISATIONS: tuple[str, ...] = ("kn_r2", "kn_r")

FIT_OK, NOT_EXPONENTIAL, NO_DECAY = "ok", "not_exponential", "no_decay"
FIT_FLAGS: tuple[str, ...] = (FIT_OK, NOT_EXPONENTIAL, NO_DECAY)
"""Values of :attr:`AttritionFit.flag` (the ``fit_flag`` column of the attrition fits)."""
NO_DECAY_MIN = 1.0e-9
"""Smallest decay 1 − ⟨M⟩(Γ_end) whose fitted rate is trusted. ⟨M⟩ is a mean of float64 values near 1
(ε = 2.2e-16), so the rate carries a round-off error of order ε/decay: measured on uniform slip work
(exact rate known) 4e-8 relative at a decay of 1.8e-10, 7e-5 at 1.8e-12 and 9 % at 1.8e-15; 1e-9
keeps it below ~1e-6. Zero slip work (no shear) gives decay 0 and ω̂ = 0: flagged here too. Above it
a small decay is not a failure: the fit is then the initial slope, the small-ξ limit ω̂ is meant to be."""
NOT_EXPONENTIAL_RELATIVE_RMS = 1.0e-3
"""Largest rms residual of eq. (4) against the mean normalised slip work, over the decay at the end
(``relative_rms_vs_work``), of an exponential decay. Against the work the slip-rate fluctuations drop
out and what is left is the ensemble of unequal exponentials (Jensen, the paper's ξ = 1 effect), whose
ω̂ falls below the small-ξ limit: measured bias ≈ 13 × relative_rms_vs_work (lognormal synthetic slip
work, per-particle spreads 0.05–0.5; 11 × on the example shear cell), so 1e-3 flags a bias above ≈ 1 %."""


def _slip_work_2d(slip_work_j: ArrayLike) -> NDArray[np.float64]:
    work = np.asarray(slip_work_j, dtype=float)
    if work.ndim != 2:
        raise ValueError(f"slip_work_j must be 2-D (samples S, particles P), got shape {work.shape}")
    if work.shape[0] < 1 or work.shape[1] < 1:
        raise ValueError(f"slip_work_j needs at least one sample and one particle, got shape {work.shape}")
    if not np.all(np.isfinite(work)):
        bad = float(work[~np.isfinite(work)][0])
        raise ValueError(f"slip_work_j must be finite, got {bad!r}")
    if np.any(work < 0.0):
        raise ValueError(f"slip_work_j must be ≥ 0 J, got min {float(np.min(work))!r}")
    return work


def _strain_for_work(
    strain: ArrayLike, work: NDArray[np.float64], initial_strain: float
) -> NDArray[np.float64]:
    """Validate the end-of-interval strains against the work array; return Γ including Γ_0 (length S+1)."""
    gamma = np.asarray(strain, dtype=float)
    if gamma.ndim != 1 or gamma.shape[0] != work.shape[0]:
        raise ValueError(
            f"strain must be 1-D with one value per sample interval (S = {work.shape[0]} from slip_work_j "
            f"of shape {work.shape}), got shape {gamma.shape}"
        )
    gamma0 = checks.non_negative("initial_strain", initial_strain)
    full = np.concatenate(([gamma0], gamma))
    if not np.all(np.isfinite(full)):
        raise ValueError(f"strain must be finite, got {float(gamma[~np.isfinite(gamma)][0])!r}")
    steps = np.diff(full)
    if np.any(steps <= 0.0):
        k = int(np.argmin(steps))
        raise ValueError(
            f"strain must increase strictly from initial_strain = {gamma0!r}, "
            f"got {float(full[k])!r} then {float(full[k + 1])!r}"
        )
    return full


# --------------------------------------------------------------------------------------------------------
# Law (3): attritable mass fraction
# --------------------------------------------------------------------------------------------------------


def energy_scale(kn_n_per_m: float, radius_m: ArrayLike, normalisation: str = "kn_r2") -> NDArray[np.float64]:
    """Energy scale E_i of the attrition law, eq. (3): the slip work is normalised as W_ic/E_i.

    ``"kn_r2"`` (default): E_i = K_n R_i² (J), dimensionally consistent; ξ is dimensionless.
    ``"kn_r"``: E_i = K_n R_i (N), the paper's literal eq. (3). W/E then has units of metres, so for the
    exponent to be dimensionless ξ carries units of 1/m (and ω̂ = rate/ξ units of m). For a single radius
    E(kn_r2)/E(kn_r) = R, so at equal ξ the decay rates obey rate(kn_r) = R·rate(kn_r2) (R in metres).
    """
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation must be one of {NORMALISATIONS}, got {normalisation!r}")
    kn = checks.positive("kn_n_per_m", kn_n_per_m)
    radius = np.asarray(radius_m, dtype=float)
    if not np.all(np.isfinite(radius)) or np.any(radius <= 0.0):
        raise ValueError(f"radius_m must be finite and > 0 m, got min {float(np.min(radius))!r}")
    if normalisation == "kn_r2":
        return kn * radius**2
    return kn * radius


def attritable_mass(slip_work_j: ArrayLike, xi: float, energy_scale: ArrayLike) -> NDArray[np.float64]:
    """Attritable mass fraction M[k, p] from law (3), shape (S+1, P), row 0 = M(Γ_0) = 1.

    M[k, p] = exp(−ξ Σ_{j≤k} W[j, p] / E_p) — eq. (3) M_i ← M_i exp(−ξ W_ic/E_i) applied to every contact
    and step, collapsed to the cumulative slip work per particle.

    Parameters
    ----------
    slip_work_j:
        (S, P) slip work increments per sample interval and particle (J), finite and ≥ 0.
    xi:
        Attrition efficiency ξ > 0 (dimensionless for E = K_n R²; 1/m for E = K_n R).
    energy_scale:
        E_p per particle, shape (P,) or scalar, > 0 (see :func:`energy_scale`).
    """
    work = _slip_work_2d(slip_work_j)
    xi_f = checks.positive("xi", xi)
    scale = np.asarray(energy_scale, dtype=float)
    if scale.ndim > 1 or (scale.ndim == 1 and scale.shape[0] != work.shape[1]):
        raise ValueError(
            f"energy_scale must be a scalar or have one value per particle (P = {work.shape[1]}), "
            f"got shape {scale.shape}"
        )
    if not np.all(np.isfinite(scale)) or np.any(scale <= 0.0):
        raise ValueError(f"energy_scale must be finite and > 0, got min {float(np.min(scale))!r}")
    cumulative = np.cumsum(work, axis=0) / scale
    mass = np.empty((work.shape[0] + 1, work.shape[1]), dtype=float)
    mass[0] = 1.0
    mass[1:] = np.exp(-xi_f * cumulative)
    return mass


def ensemble_mean(mass_fraction: ArrayLike, weights: ArrayLike | None = None) -> NDArray[np.float64]:
    """Ensemble average ⟨M⟩ over particles (axis 1) of an (S+1, P) array, eq. (4)'s left-hand side.

    ``weights`` (shape (P,), e.g. particle masses) gives a weighted mean — the mass-weighted mean is the
    analogue of a sieve mass fraction. The default is the plain mean over particles, as in the paper.
    """
    mass = np.asarray(mass_fraction, dtype=float)
    if mass.ndim != 2:
        raise ValueError(f"mass_fraction must be 2-D (samples, particles), got shape {mass.shape}")
    if weights is None:
        return mass.mean(axis=1)
    w = np.asarray(weights, dtype=float)
    if w.shape != (mass.shape[1],):
        raise ValueError(f"weights must have shape ({mass.shape[1]},), got {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0.0) or not np.sum(w) > 0.0:
        raise ValueError(f"weights must be finite, ≥ 0 and not all zero, got min {float(np.min(w))!r}")
    return mass @ (w / np.sum(w))


# --------------------------------------------------------------------------------------------------------
# Normalisation-free rate: slip work per unit strain
# --------------------------------------------------------------------------------------------------------


def slip_work_per_strain(strain: ArrayLike, slip_work_j: ArrayLike, initial_strain: float = 0.0) -> float:
    """Mean cumulative slip work per particle per unit shear strain, w_Γ (J).

    Slope of the least-squares line through the origin of ⟨Σ_{j≤k} W[j, p]⟩_p vs (Γ_k − Γ_0):
    w_Γ = Σ_k ΔΓ_k C_k / Σ_k ΔΓ_k², with C_k the particle-mean cumulative work. Independent of K_n, ξ and
    of the normalisation of eq. (3).
    """
    work = _slip_work_2d(slip_work_j)
    gamma = _strain_for_work(strain, work, initial_strain)
    dgamma = gamma[1:] - gamma[0]
    cumulative = np.cumsum(work, axis=0).mean(axis=1)
    return float(np.dot(dgamma, cumulative) / np.dot(dgamma, dgamma))


def attrition_per_joule(alpha_b: float, work_per_strain_j: float) -> float:
    """Fraction of attritable mass lost per joule of slip work per particle, α/w_Γ (1/J).

    For the laboratory rate α_B this is the normalisation-free result: what the lab attrition per unit strain
    implies per joule of the DEM's slip work per particle, independent of K_n and of E_i (as long as the
    slip work itself is). For a DEM decay rate k fitted at efficiency ξ the same ratio k/w_Γ is the DEM-side
    equivalent; in the small-ξ limit k/w_Γ → ξ ⟨w_Γ,p/E_p⟩/⟨w_Γ,p⟩, a slip-work-weighted mean of ξ/E_p
    ("ξ/⟨E⟩-ish"; exactly ξ/E for a single radius and uniform work). Hence ξ_B = (α_B/w_Γ)/(k/(ξ w_Γ)).
    """
    alpha = checks.non_negative("alpha_b", alpha_b)
    work = checks.positive("work_per_strain_j", work_per_strain_j)
    return alpha / work


def attrition_per_specific_work(
    alpha_b: float, work_per_strain_j: float, mean_particle_mass_kg: float
) -> float:
    """Fraction of attritable mass lost per J/kg of specific slip work, α·m/w_Γ (kg/J).

    The specific slip work per unit strain is w_Γ/m (J/kg), m the mean particle mass; see
    :func:`attrition_per_joule` for the meaning and the DEM-side equivalent.
    """
    mass = checks.positive("mean_particle_mass_kg", mean_particle_mass_kg)
    return attrition_per_joule(alpha_b, work_per_strain_j) * mass


# --------------------------------------------------------------------------------------------------------
# Law (3) → ⟨M⟩ → fit (4)
# --------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AttritionFit:
    """Result of :func:`fit_attrition`: eq. (4) fitted to ⟨M⟩(Γ) from law (3) at efficiency ξ.

    ``omega_hat`` ω̂ = rate/ξ (per unit strain, in units of E: dimensionless for ``"kn_r2"``, metres for
    ``"kn_r"``); ``omega_hat_se`` = rate_se/ξ. ``work_per_strain_j`` is the normalisation-free w_Γ (J).
    ``decay_at_end`` = 1 − ⟨M⟩(Γ_end). ``fit_vs_work`` is eq. (4) fitted to the same ⟨M⟩ against the
    mean normalised cumulative slip work instead of Γ: slip-rate fluctuations, common to every ξ, drop
    out, and only the non-exponential part of the decay remains (an ensemble of exponentials with
    unequal slip work is not an exponential — Jensen — so strong decays fit worse). :attr:`flag`
    judges the fit: ``no_decay`` below :data:`NO_DECAY_MIN`, ``not_exponential`` above
    :data:`NOT_EXPONENTIAL_RELATIVE_RMS`, else ``ok``.
    """

    xi: float
    normalisation: str
    fit: ExponentialFit
    omega_hat: float
    omega_hat_se: float
    work_per_strain_j: float
    decay_at_end: float
    fit_vs_work: ExponentialFit

    @property
    def rate(self) -> float:
        """Fitted decay rate k = ξω̂ per unit strain."""
        return self.fit.rate

    @property
    def r2(self) -> float:
        return self.fit.r2

    @property
    def rms_residual(self) -> float:
        return self.fit.rms_residual

    @property
    def relative_rms(self) -> float:
        """rms residual of eq. (4) against Γ over the decay at the end (inf without decay)."""
        return _relative(self.fit.rms_residual, self.decay_at_end)

    @property
    def relative_rms_vs_work(self) -> float:
        """rms residual of eq. (4) against the mean normalised slip work over the decay at the end."""
        return _relative(self.fit_vs_work.rms_residual, self.decay_at_end)

    @property
    def flag(self) -> str:
        """One of :data:`FIT_FLAGS` (:func:`fit_flag`)."""
        return fit_flag(self.decay_at_end, self.relative_rms_vs_work)

    @property
    def rate_per_joule(self) -> float:
        """DEM-side k/w_Γ (1/J): attrition per joule of slip work per particle at this ξ."""
        return attrition_per_joule(self.fit.rate, self.work_per_strain_j)


def fit_attrition(
    strain: ArrayLike,
    slip_work_j: ArrayLike,
    radius_m: ArrayLike,
    kn_n_per_m: float,
    xi: float,
    normalisation: str = "kn_r2",
    initial_strain: float = 0.0,
    weights: ArrayLike | None = None,
) -> AttritionFit:
    """Law (3) → ensemble mean ⟨M⟩ → least-squares fit of eq. (4) ⟨M⟩(Γ) = A exp(−ξ ω̂ Γ).

    Parameters
    ----------
    strain:
        (S,) shear strain at the end of each sample interval, strictly increasing above ``initial_strain``.
    slip_work_j:
        (S, P) slip work increments (J).
    radius_m:
        (P,) particle radii (m), or a scalar for a monodisperse sample.
    kn_n_per_m:
        Linear normal contact stiffness K_n (N/m).
    xi:
        Attrition efficiency ξ > 0.
    normalisation:
        One of :data:`NORMALISATIONS`; see :func:`energy_scale`.
    initial_strain:
        Γ_0 at which M = 1 (row 0 of the mass array); 0 by default.
    weights:
        Optional per-particle weights for the ensemble mean (e.g. masses); plain mean by default.
    """
    work = _slip_work_2d(slip_work_j)
    gamma = _strain_for_work(strain, work, initial_strain)
    scale = energy_scale(kn_n_per_m, radius_m, normalisation)
    mass = attritable_mass(work, xi, scale)
    mean_mass = ensemble_mean(mass, weights)
    # the same ⟨M⟩ against the mean normalised cumulative slip work (same weights as ⟨M⟩)
    normalised = np.cumsum(work, axis=0) / np.broadcast_to(scale, work.shape[1:])
    mean_work = np.concatenate([[0.0], ensemble_mean(normalised, weights)])
    with warnings.catch_warnings():  # constant ⟨M⟩ (no decay) has no covariance: flagged ``no_decay``
        warnings.simplefilter("ignore", OptimizeWarning)
        fit = fit_exponential(gamma, mean_mass)
        vs_work = fit_exponential(mean_work, mean_mass) if np.ptp(mean_work) > 0.0 else fit
    xi_f = float(xi)
    return AttritionFit(
        xi=xi_f,
        normalisation=normalisation,
        fit=fit,
        omega_hat=fit.rate / xi_f,
        omega_hat_se=fit.rate_se / xi_f,
        work_per_strain_j=slip_work_per_strain(strain, work, initial_strain),
        decay_at_end=float(1.0 - mean_mass[-1]),
        fit_vs_work=vs_work,
    )


def fit_flag(decay_at_end: float, relative_rms_vs_work: float) -> str:
    """``no_decay`` if the decay 1 − ⟨M⟩(Γ_end) is below :data:`NO_DECAY_MIN` (the rate is round-off or
    0), ``not_exponential`` if ``relative_rms_vs_work`` exceeds :data:`NOT_EXPONENTIAL_RELATIVE_RMS`
    (ω̂ biased below the small-ξ limit), else ``ok``."""
    if not decay_at_end >= NO_DECAY_MIN:
        return NO_DECAY
    if not relative_rms_vs_work <= NOT_EXPONENTIAL_RELATIVE_RMS:
        return NOT_EXPONENTIAL
    return FIT_OK


def _relative(rms: float, decay: float) -> float:
    return rms / decay if decay > 0.0 else math.inf
