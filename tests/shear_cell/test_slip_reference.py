"""The slip-work estimator against the every-step reference on a tiny real shear run (docs/design.md §6).

The CI cell is compacted and sheared for a few hundred steps with atoms and contacts dumped every
step (Hooke and Hertz at 24.8 kPa, Hooke at 150 kPa). The reference
(:mod:`tests.shear_cell.slip_reference`) takes the slip length the friction cap removed from each
contact's history between consecutive frames; the estimator samples every step. Before the fix the
estimator caught ~0.8 of the reference (a quarter of the sliding contacts were taken as stuck
because the dumped F_n is not the force step's).
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from cavefrag.shear_cell import setup as cell_setup
from cavefrag.shear_cell.runs import read_shear_run, run_compaction, run_shear
from tests.shear_cell.cells import cell
from tests.shear_cell.slip_reference import reference_from_run

pytestmark = pytest.mark.liggghts
SIGMA_N_PA = 24.8e3
SHEAR_STEPS = 600
TOTAL_TOLERANCE = 0.01  # the estimator's total slip work within 1 % of the reference
MEDIAN_TOLERANCE = 0.02  # the per-particle median relative error within 2 %


def first_thermo_step(log_text: str) -> int:
    """The step of the first thermo row of a LIGGGHTS log: where the run really started."""
    match = re.search(r"^\s*Step\s.*\n\s*(\d+)\s", log_text, re.M)
    assert match, "no thermo table in the log"
    return int(match.group(1))


@pytest.fixture(
    scope="module",
    params=[("hooke/stiffness", SIGMA_N_PA), ("hertz", SIGMA_N_PA), ("hooke/stiffness", 150e3)],
    ids=["hooke-24.8kPa", "hertz-24.8kPa", "hooke-150kPa"],
)
def every_step(request, tmp_path_factory):
    model, sigma_n_pa = request.param
    setup = cell(sample_every_steps=1, contact_model=model)
    workdir = tmp_path_factory.mktemp("every_step")
    compact = run_compaction(setup, sigma_n_pa, workdir, workdir / "compact.log")
    strain = SHEAR_STEPS * setup.plate_speed_m_s * setup.timestep_s / compact["gap_m"]
    short = dataclasses.replace(setup, strain_target=strain)
    run_shear(short, sigma_n_pa, compact["gap_m"], workdir, workdir / "shear.log")
    history = read_shear_run(short, workdir, compact["restart_step"])
    reference = reference_from_run(workdir, short.timestep_s, short.contact_law.tangential_stiffness)
    return compact, history, reference, workdir, short


def _common(history, reference, start_step):
    steps = np.intersect1d(history.step, reference.steps)
    steps = steps[steps > start_step]
    return np.searchsorted(history.step, steps), np.searchsorted(reference.steps, steps)


def test_samples_start_after_the_step_the_restart_holds(every_step):
    compact, history, _, workdir, _ = every_step
    start = first_thermo_step((workdir / "shear.log").read_text())
    assert compact["restart_step"] == start
    assert history.step[0] > start  # a sample at the start step would be a Γ = 0 sample
    assert np.all(history.strain > 0.0)


def test_total_slip_work_matches_the_every_step_reference(every_step):
    compact, history, reference, _, _ = every_step
    est, ref = _common(history, reference, compact["restart_step"])
    ratio = history.slip_total_j[est].sum() / reference.total_j[ref].sum()
    assert ratio == pytest.approx(1.0, abs=TOTAL_TOLERANCE)


def test_per_particle_slip_work_matches_the_every_step_reference(every_step):
    compact, history, reference, _, _ = every_step
    est, ref = _common(history, reference, compact["restart_step"])
    sample = reference.types == cell_setup.SAMPLE_TYPE
    assert np.array_equal(reference.ids[sample], history.particle_id)
    estimated = history.slip_work_j[est].sum(axis=0)
    exact = reference.per_atom_j[ref][:, sample].sum(axis=0)
    worked = exact > 0.0
    assert worked.mean() > 0.9
    assert np.median(np.abs(estimated[worked] / exact[worked] - 1.0)) < MEDIAN_TOLERANCE


def test_no_contact_exceeds_the_cap_of_the_force_step(every_step):
    """With the force step's F_n, K_t|h| ≤ μ|F_n| holds for every contact (to the 6 digits of the
    dumped history); against the dumped F_n 9 % of the contacts exceeded it by more than 1e-4.
    The frame of the start step is not a force step (the run's setup neither advances nor caps)."""
    from cavefrag.shear_cell.runs import read_shear_frames
    from cavefrag.shear_cell.slipwork import slip_sample

    compact, _, _, workdir, setup = every_step
    atoms, contacts = read_shear_frames(workdir)
    pairs = [(a, c) for a, c in zip(atoms, contacts, strict=True) if a.step > compact["restart_step"]]
    ratios = np.concatenate([slip_sample(a, c, setup).force_ratio for a, c in pairs])
    ratios = ratios[np.isfinite(ratios)]
    assert ratios.max() < 1.0 + 1e-4
    assert np.mean(ratios > 1.0 - setup.slip_tolerance) > 0.1  # a good share of the contacts slides
