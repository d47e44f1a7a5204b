"""Shear-study figures against closed forms."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cavefrag.shear_cell import attrition
from cavefrag.shear_cell.study import StudyRun
from cavefrag.studies.shear_study import per_particle_error, shear_metrics

KN, R = 1500.0, 5e-4


def uniform_run(work_per_strain_j: float, samples: int = 200, particles: int = 50) -> StudyRun:
    strain = np.linspace(0.1, 20.0, samples)
    dg = np.diff(np.concatenate([[0.0], strain]))
    work = np.outer(dg, np.full(particles, work_per_strain_j))
    return StudyRun(24800.0, strain, work, np.full(particles, R), np.ones(particles), KN)


def test_uniform_slip_work_gives_the_closed_form_omega_hat() -> None:
    """Equal slip work w per unit strain for every particle: ⟨M⟩ = exp(−ξ w Γ / (K_n R²)), so
    ω̂ = w / (K_n R²) exactly and the spread (coefficient of variation) is 0."""
    w = 2e-6
    figures = shear_metrics(uniform_run(w), 0.1, KN, "kn_r2")
    assert figures["omega_hat"] == pytest.approx(w / (KN * R**2), rel=1e-9)
    assert figures["work_per_strain_j"] == pytest.approx(w, rel=1e-9)
    assert figures["heterogeneity_cv"] == pytest.approx(0.0, abs=1e-12)


def test_omega_hat_is_held_at_the_reference_energy_scale() -> None:
    """A run at twice K_n with the same slip work has the same ω̂ when the scale K_n is held fixed."""
    run = uniform_run(2e-6)
    stiff = StudyRun(run.sigma_n_pa, run.strain, run.slip_work_j, run.radius_m, run.mass_kg, 2 * KN)
    assert shear_metrics(stiff, 0.1, KN, "kn_r2")["omega_hat"] == pytest.approx(
        shear_metrics(run, 0.1, KN, "kn_r2")["omega_hat"], rel=1e-12
    )
    assert attrition.energy_scale(KN, R) == pytest.approx(KN * R**2)


def test_spread_of_slip_work_is_the_coefficient_of_variation() -> None:
    run = uniform_run(2e-6, particles=4)
    run.slip_work_j[:] *= np.array([0.5, 1.0, 1.0, 1.5])
    assert shear_metrics(run, 0.1, KN, "kn_r2")["heterogeneity_cv"] == pytest.approx(
        np.std([0.5, 1, 1, 1.5]), rel=1e-12
    )


def test_per_particle_error_is_the_median_over_common_ids() -> None:
    ref = pd.Series([1.0, 2.0, 4.0, 0.0], index=[3, 1, 2, 9])
    own = pd.Series([1.1, 2.0, 3.0, 5.0], index=[3, 1, 2, 7])  # id 7 is not in the reference; 9 never slid
    assert per_particle_error(own, ref) == pytest.approx(0.1)
