"""A synthetic shear-cell history file (``history.h5``) for the tests of the jobs that read one."""

from __future__ import annotations

import numpy as np

from cavefrag.liggghts.history import write_history


def write_synthetic_history(path, sigma_n_pa, config_hash="h", samples=120, particles=150, seed=0):
    """A shear history whose particles gain slip work at steady rates ∝ σ_N (strain to 12.5)."""
    rng = np.random.default_rng(seed)
    strain = np.linspace(12.5 / samples, 12.5, samples)
    rates = rng.lognormal(np.log(1e-5 * sigma_n_pa / 24800.0), 0.5, particles)  # J per unit strain
    work = np.outer(np.full(samples, 12.5 / samples), rates)
    datasets = {
        "strain": (strain, "1"),
        "slip_work_j": (work, "J"),
        "radius_m": (np.full(particles, 5.5e-4), "m"),
        "mass_kg": (np.full(particles, 1.742e-6), "kg"),
        "particle_id": (np.arange(particles) + 10, "1"),
    }
    write_history(path, datasets, {"sigma_n_target_pa": sigma_n_pa, "kn_n_per_m": 1500.0}, config_hash)
    return path
