"""Slip work of toy shear-cell runs for the attrition tests: one particle size and stiffness, uniform or
heterogeneous (persistent per-particle and per-sample lognormal) work per sample."""

from __future__ import annotations

import numpy as np

R_M = 1.5e-3  # particle radius (m)
KN = 2.5e3  # soft, PFC-like normal stiffness (N/m), docs/design.md §6
E_R2 = KN * R_M**2  # J


def uniform_run(n_samples: int = 100, n_particles: int = 7, w_j: float = 1.0e-5, dgamma: float = 0.5):
    strain = dgamma * np.arange(1, n_samples + 1)
    work = np.full((n_samples, n_particles), w_j)
    return strain, work


def heterogeneous_run(seed: int = 20030101, n_samples: int = 200, n_particles: int = 1000):
    """Persistent per-particle lognormal factor × per-sample lognormal events, mean w/E = 0.015 per sample."""
    rng = np.random.default_rng(seed)
    sigma_particle, sigma_sample, mean_w_over_e = 0.2, 0.5, 0.015
    per_particle = rng.lognormal(-(sigma_particle**2) / 2, sigma_particle, n_particles)
    per_sample = rng.lognormal(-(sigma_sample**2) / 2, sigma_sample, (n_samples, n_particles))
    strain = 0.5 * np.arange(1, n_samples + 1)
    return strain, mean_w_over_e * E_R2 * per_particle * per_sample
