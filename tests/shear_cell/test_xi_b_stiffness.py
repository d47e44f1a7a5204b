"""Real LIGGGHTS: ξ_B through the cave's measure is a number of the rock, not of the contact stiffness."""

from __future__ import annotations

import pytest
import yaml

from cavefrag.core.schema import load_schema
from cavefrag.shear_cell import attrition, lab
from cavefrag.shear_cell.breakage_calibration import LabMaterial, calibrate_xi
from cavefrag.shear_cell.runs import read_shear_run, run_compaction, run_shear
from tests.shear_cell.cells import REPO, cell

SIGMA_N_PA = 24.8e3
pytestmark = pytest.mark.liggghts


def xi_b_both_ways(kn: float, workdir) -> tuple[float, float]:
    """(ξ_B through the breakage model, ξ_B = α_B/ω̂ of law 3) of a tiny cell at K_n."""
    setup = cell(strain_target=1.5, kn_n_per_m=kn)
    compact = run_compaction(setup, SIGMA_N_PA, workdir, workdir / "compact.log")
    run_shear(setup, SIGMA_N_PA, compact["gap_m"], workdir, workdir / "shear.log")
    history = read_shear_run(setup, workdir, compact["restart_step"])
    lab_fit = lab.lab_decay_rate(*lab.read_lab_data(lab.reference_lab_data_path()))
    ore = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["ore"]
    material = LabMaterial.from_config(lab_material_defaults(), ore)
    breakage = calibrate_xi(history.strain, history.slip_work_j, history.mass_kg, lab_fit, material).xi_b
    law3 = attrition.fit_attrition(history.strain, history.slip_work_j, history.radius_m, kn, 0.1)
    return breakage, lab.xi_b(lab_fit.rate, law3.omega_hat)[0]


def lab_material_defaults() -> dict:
    """The schema defaults of ``attrition.lab_material`` (the lab material the workflow uses)."""
    props = load_schema()["properties"]["attrition"]["properties"]["lab_material"]["properties"]
    return {k: p["default"] for k, p in props.items()}


def test_quadrupling_k_n_leaves_the_breakage_xi_b_and_quadruples_law_3s(tmp_path):
    """Slip work under a servo-held σ_N is μ|F_n| × slip distance, both set by σ_N and the geometry:
    the calibrated ξ_B moves by 17 % on this 300-particle cell at Γ = 1.5 (3.6 % on the default cell,
    benchmarks/results/xi_b_stiffness.md), while law 3's, normalised by K_n R², follows K_n."""
    soft = xi_b_both_ways(750.0, tmp_path / "soft")
    stiff = xi_b_both_ways(3000.0, tmp_path / "stiff")
    assert stiff[0] / soft[0] == pytest.approx(1.0, abs=0.25)
    assert stiff[1] / soft[1] == pytest.approx(4.0, rel=0.25)
