"""Granular contact mechanics as LIGGGHTS 3.8 computes it (``pair_style gran``), for post-processing.

The shear cell's slip and energy estimators need the same contact quantities the cave scene will:
tangential stiffness, stored elastic energy and the effective mass of a pair. Linear
(``hooke/stiffness``: K_n, K_t in N/m) and Hertz–Mindlin (``hertz``: from E and ν) are covered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

CONTACT_MODELS = ("hooke/stiffness", "hertz")
"""Contact models the decks may use (fixed choices)."""


@dataclass(frozen=True)
class ContactLaw:
    """The contact parameters of one scene (SI): model, linear stiffnesses, elastic constants."""

    model: str
    kn_n_per_m: float
    kt_n_per_m: float
    youngs_modulus_pa: float
    poisson_ratio: float

    def __post_init__(self) -> None:
        if self.model not in CONTACT_MODELS:
            raise ValueError(f"contact model {self.model!r} is not one of {CONTACT_MODELS}")

    def tangential_stiffness(
        self, radius_i: ArrayLike, radius_j: ArrayLike, overlap_m: ArrayLike
    ) -> NDArray[np.float64]:
        """K_t of each contact: constant for hooke/stiffness; 8 G* sqrt(R* δ) for Hertz–Mindlin."""
        overlap = np.asarray(overlap_m, dtype=float)
        if self.model == "hooke/stiffness":
            return np.full(overlap.shape, self.kt_n_per_m)
        shear_modulus = self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
        g_eff = shear_modulus / (2.0 * (2.0 - self.poisson_ratio))
        return 8.0 * g_eff * np.sqrt(effective_radius(radius_i, radius_j) * np.maximum(overlap, 0.0))

    def normal_elastic_energy(
        self, radius_i: ArrayLike, radius_j: ArrayLike, overlap_m: ArrayLike
    ) -> NDArray[np.float64]:
        """Stored normal spring energy: ½ K_n δ² (linear) or (8/15) E* sqrt(R*) δ^(5/2) (Hertz)."""
        delta = np.maximum(np.asarray(overlap_m, dtype=float), 0.0)
        if self.model == "hooke/stiffness":
            return 0.5 * self.kn_n_per_m * delta**2
        e_eff = self.youngs_modulus_pa / (2.0 * (1.0 - self.poisson_ratio**2))
        return 8.0 / 15.0 * e_eff * np.sqrt(effective_radius(radius_i, radius_j)) * delta**2.5


def effective_radius(radius_i: ArrayLike, radius_j: ArrayLike) -> NDArray[np.float64]:
    """R* = R_i R_j / (R_i + R_j) (m)."""
    ri, rj = np.asarray(radius_i, dtype=float), np.asarray(radius_j, dtype=float)
    return ri * rj / (ri + rj)


def effective_mass(
    mass_i: ArrayLike, mass_j: ArrayLike, frozen_i: ArrayLike, frozen_j: ArrayLike
) -> NDArray[np.float64]:
    """m* of each pair as LIGGGHTS uses it in the damping force: m_i m_j/(m_i + m_j), except that a
    frozen (infinitely heavy) partner leaves the other particle's own mass."""
    mi, mj = np.asarray(mass_i, dtype=float), np.asarray(mass_j, dtype=float)
    fi, fj = np.asarray(frozen_i, dtype=bool), np.asarray(frozen_j, dtype=bool)
    reduced = mi * mj / (mi + mj)
    return np.where(fi & fj, np.inf, np.where(fi, mj, np.where(fj, mi, reduced)))
