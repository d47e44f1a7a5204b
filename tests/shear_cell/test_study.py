"""The attrition study of the shear cell (cavefrag.shear_cell.study): the fits table carries each fit's
flag, and ω̂ and ξ_B use only the fits flagged ok."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.shear_cell import lab
from cavefrag.shear_cell.breakage_calibration import LabMaterial
from cavefrag.shear_cell.study import StudyRun, fit_table, xi_b_summary
from tests.shear_cell.slip_runs import KN, R_M, heterogeneous_run


def test_the_fits_table_carries_the_flag_and_omega_hat_uses_only_ok_fits(ore):
    strain, work = heterogeneous_run(n_samples=100, n_particles=300)
    run = StudyRun(24.8e3, strain, work, np.full(work.shape[1], R_M), np.ones(work.shape[1]), KN)
    runs = {24.8e3: run}
    plan = [("xi", 1e-13, 24.8e3), ("xi", 1e-3, 24.8e3), ("xi", 1.0, 24.8e3)]
    fits, _ = fit_table(runs, plan, "kn_r2")
    assert fits.fit_flag.tolist() == ["no_decay", "ok", "not_exponential"]
    lab_strain, lab_fraction = lab.read_lab_data(lab.reference_lab_data_path())
    material = LabMaterial(ore, 4.0e-3, 2.8e-3, "assumed")
    summary = xi_b_summary(fits, runs, lab_strain, lab_fraction, 24.8e3, material)
    assert summary["study_xi"]["omega_hat"] == fits.omega_hat[1]  # the ξ = 1e-13 fit is left out
    assert summary["study_xi"]["omega_hat_from_xi"] == [1e-3]
    assert summary["study_xi"]["fit_flag"] == {"1e-13": "no_decay", "0.001": "ok", "1": "not_exponential"}
    with pytest.raises(ValueError, match=r"no fit with ξ < 1 is flagged 'ok' \(ξ = 1e-13: no_decay\)"):
        xi_b_summary(fits.drop(index=[1, 2]), runs, lab_strain, lab_fraction, 24.8e3, material)
