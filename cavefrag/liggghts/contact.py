"""Granular contact mechanics as LIGGGHTS 3.8 computes it (``pair_style gran``), for post-processing.

The shear cell's slip and energy estimators need the same contact quantities the cave scene will:
the normal force and damping of the force step, the tangential stiffness, the stored elastic energy
and the effective mass of a pair. Two models, as in LIGGGHTS's sources:

* ``hooke/stiffness`` (``normal_model_hooke_stiffness.h``): F_n = K_n δ − γ_n v_n with constant K_n,
  K_t (N/m) and γ_n = m* gamman, γ_t = m* gammat (the ``gamman``/``gammat`` properties, 1/s);
* ``hertz`` (``normal_model_hertz.h``): k_n = 4/3 Y* sqrt(R* δ), F_n = k_n δ − γ_n v_n,
  K_t = 8 G* sqrt(R* δ), γ_{n,t} = −2 sqrt(5/6) β sqrt(S_{n,t} m*) with S_n = 2 Y* sqrt(R* δ),
  S_t = K_t and β = ln e / sqrt(ln² e + π²); Y* = E/(2(1 − ν²)) and G* = E/(4(2 − ν)(1 + ν)) for one
  material (``global_properties.cpp``).

v_n is the normal relative velocity (positive when separating), so the damping force −γ_n v_n and its
dissipation rate γ_n v_n². Tangential damping (γ_t |v_t|²) acts only while a contact sticks
(``tangential_model_history.h``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

CONTACT_MODELS = ("hooke/stiffness", "hertz")
"""Contact models the decks may use (fixed choices)."""


@dataclass(frozen=True)
class ContactLaw:
    """The contact parameters of one scene (SI): model, linear stiffnesses and damping rates (used by
    ``hooke/stiffness``), elastic constants and restitution (used by ``hertz``)."""

    model: str
    kn_n_per_m: float
    kt_n_per_m: float
    youngs_modulus_pa: float
    poisson_ratio: float
    restitution: float
    gamman_per_s: float
    gammat_per_s: float

    def __post_init__(self) -> None:
        if self.model not in CONTACT_MODELS:
            raise ValueError(f"contact model {self.model!r} is not one of {CONTACT_MODELS}")

    @property
    def _y_eff(self) -> float:
        return self.youngs_modulus_pa / (2.0 * (1.0 - self.poisson_ratio**2))

    @property
    def _g_eff(self) -> float:
        return self.youngs_modulus_pa / (4.0 * (2.0 - self.poisson_ratio) * (1.0 + self.poisson_ratio))

    @property
    def _beta(self) -> float:
        log_e = math.log(self.restitution)
        return log_e / math.sqrt(log_e**2 + math.pi**2)

    def _root(self, radius_i: ArrayLike, radius_j: ArrayLike, overlap_m: ArrayLike) -> NDArray[np.float64]:
        """sqrt(R* δ) (m), δ clipped at 0."""
        delta = np.maximum(np.asarray(overlap_m, dtype=float), 0.0)
        return np.sqrt(effective_radius(radius_i, radius_j) * delta)

    def tangential_stiffness(
        self, radius_i: ArrayLike, radius_j: ArrayLike, overlap_m: ArrayLike
    ) -> NDArray[np.float64]:
        """K_t of each contact: constant for hooke/stiffness; 8 G* sqrt(R* δ) for Hertz–Mindlin."""
        overlap = np.asarray(overlap_m, dtype=float)
        if self.model == "hooke/stiffness":
            return np.full(overlap.shape, self.kt_n_per_m)
        return 8.0 * self._g_eff * self._root(radius_i, radius_j, overlap)

    def normal_force(
        self,
        radius_i: ArrayLike,
        radius_j: ArrayLike,
        overlap_m: ArrayLike,
        normal_velocity_m_s: ArrayLike,
        effective_mass_kg: ArrayLike,
    ) -> NDArray[np.float64]:
        """F_n = k_n δ − γ_n v_n (N, repulsive positive), as LIGGGHTS's force step computes it."""
        delta = np.maximum(np.asarray(overlap_m, dtype=float), 0.0)
        if self.model == "hooke/stiffness":
            elastic = self.kn_n_per_m * delta
        else:
            elastic = 4.0 / 3.0 * self._y_eff * self._root(radius_i, radius_j, delta) * delta
        gamma_n, _ = self.damping_coefficients(radius_i, radius_j, delta, effective_mass_kg)
        return elastic - gamma_n * np.asarray(normal_velocity_m_s, dtype=float)

    def damping_coefficients(
        self, radius_i: ArrayLike, radius_j: ArrayLike, overlap_m: ArrayLike, effective_mass_kg: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(γ_n, γ_t) of each contact (N·s/m)."""
        m_eff = np.asarray(effective_mass_kg, dtype=float)
        if self.model == "hooke/stiffness":
            shape = np.broadcast(m_eff, np.asarray(overlap_m, dtype=float)).shape
            return (
                np.broadcast_to(self.gamman_per_s * m_eff, shape),
                np.broadcast_to(self.gammat_per_s * m_eff, shape),
            )
        root = self._root(radius_i, radius_j, overlap_m)
        factor = -2.0 * math.sqrt(5.0 / 6.0) * self._beta
        stiffness_n = 2.0 * self._y_eff * root
        stiffness_t = 8.0 * self._g_eff * root
        return factor * np.sqrt(stiffness_n * m_eff), factor * np.sqrt(stiffness_t * m_eff)

    def normal_elastic_energy(
        self, radius_i: ArrayLike, radius_j: ArrayLike, overlap_m: ArrayLike
    ) -> NDArray[np.float64]:
        """Stored normal spring energy: ½ K_n δ² (linear) or (8/15) Y* sqrt(R*) δ^(5/2) (Hertz)."""
        delta = np.maximum(np.asarray(overlap_m, dtype=float), 0.0)
        if self.model == "hooke/stiffness":
            return 0.5 * self.kn_n_per_m * delta**2
        return 8.0 / 15.0 * self._y_eff * np.sqrt(effective_radius(radius_i, radius_j)) * delta**2.5


def effective_radius(radius_i: ArrayLike, radius_j: ArrayLike) -> NDArray[np.float64]:
    """R* = R_i R_j / (R_i + R_j) (m)."""
    ri, rj = np.asarray(radius_i, dtype=float), np.asarray(radius_j, dtype=float)
    return ri * rj / (ri + rj)


def effective_mass(
    mass_i: ArrayLike, mass_j: ArrayLike, frozen_i: ArrayLike, frozen_j: ArrayLike
) -> NDArray[np.float64]:
    """m* of each pair as LIGGGHTS uses it in the damping force (``pair_gran_base.h``):
    m_i m_j/(m_i + m_j), except that a partner in the group of ``fix freeze`` (infinitely heavy)
    leaves the other particle's own mass. Particles moved by ``fix move`` count with their mass."""
    mi, mj = np.asarray(mass_i, dtype=float), np.asarray(mass_j, dtype=float)
    fi, fj = np.asarray(frozen_i, dtype=bool), np.asarray(frozen_j, dtype=bool)
    reduced = mi * mj / (mi + mj)
    return np.where(fi & fj, np.inf, np.where(fi, mj, np.where(fj, mi, reduced)))
