"""The shear cell's workflow jobs without LIGGGHTS: the shear run's post-processing (history, summary,
servo check, dumps removed) around a stand-in for the run, and the attrition fits of both studies on
synthetic histories."""

from __future__ import annotations

import dataclasses
import json
import logging
from types import SimpleNamespace

import numpy as np
import pytest

from cavefrag.core.files import file_record
from cavefrag.liggghts.history import read_history
from cavefrag.liggghts.runner import Launch
from cavefrag.shear_cell import jobs
from cavefrag.shear_cell.history import HISTORY_UNITS, ShearHistory
from cavefrag.shear_cell.lab import reference_lab_data_path
from cavefrag.shear_cell.setup import dem_params
from cavefrag.shear_cell.study import StudyRun
from tests.shear_cell.cells import cell_config
from tests.shear_cell.synthetic_histories import write_synthetic_history

LOG = logging.getLogger("cavefrag.tests")
STUDIES = {
    "study_xi": {"sigma_n_pa": 24800.0, "xi": [0.001, 0.01, 0.1, 1.0]},
    "study_stress": {"xi": 0.1, "sigma_n_pa": [24800.0, 50000.0]},
}
LAB_MATERIAL = {
    "a_pct": 62.0,
    "b_t_per_kwh": 0.9,
    "top_size_m": 0.004,
    "largest_sieve_m": 0.0028,
    "source": "assumed",
}
ORE_T_FAMILY = {
    "t10": [10.0, 20.0, 30.0, 40.0, 50.0],
    "t2": [35.0, 59.0, 76.0, 87.0, 94.0],
    "t4": [21.0, 38.0, 53.0, 66.0, 77.0],
    "t25": [4.8, 9.8, 15.0, 20.5, 26.0],
    "t50": [2.7, 5.5, 8.5, 11.8, 15.2],
    "t75": [2.0, 4.0, 6.2, 8.6, 11.0],
}


def test_study_plan_has_every_xi_of_study_1_and_every_stress_of_study_2():
    assert jobs.study_plan(STUDIES) == [
        ("xi", 0.001, 24800.0),
        ("xi", 0.01, 24800.0),
        ("xi", 0.1, 24800.0),
        ("xi", 1.0, 24800.0),
        ("stress", 0.1, 24800.0),
        ("stress", 0.1, 50000.0),
    ]


def test_a_study_run_reads_its_history_and_checks_the_hash(tmp_path):
    path = write_synthetic_history(tmp_path / "h.h5", 50000.0, config_hash="abc")
    run = StudyRun.read(path, expected_hash="abc")
    assert run.sigma_n_pa == 50000.0 and run.kn_n_per_m == 1500.0
    assert run.slip_work_j.shape == (120, 150) and run.particle_id[0] == 10
    with pytest.raises(ValueError, match="expected 'other'"):
        StudyRun.read(path, expected_hash="other")


def test_attrition_fits_writes_the_fits_curves_and_xi_b(tmp_path, caplog):
    histories = [
        write_synthetic_history(tmp_path / f"{s:.0f}.h5", s, seed=k) for k, s in enumerate((24800.0, 5e4))
    ]
    outputs = {name: tmp_path / f"{name}.out" for name in ("fits", "curves", "xi_b")}
    lab = reference_lab_data_path()
    with caplog.at_level(logging.INFO, logger=LOG.name):
        fits, curves, summary = jobs.attrition_fits(
            histories, lab, STUDIES, "kn_r2", LAB_MATERIAL, {"t_family": ORE_T_FAMILY}, "h", outputs, LOG
        )
    assert list(zip(fits.study, fits.xi, fits.sigma_n_pa, strict=True)) == jobs.study_plan(STUDIES)
    assert outputs["fits"].read_text() == fits.to_csv(index=False)
    assert outputs["curves"].read_text() == curves.to_csv(index=False)
    assert json.loads(outputs["xi_b"].read_text()) == json.loads(json.dumps(summary))
    assert summary["lab"]["csv"] == file_record(lab) and summary["lab"]["sigma_n_pa"] == 24800.0
    assert "xi_B through the breakage model (lab material A = 62 %" in caplog.text
    flagged = fits[fits.fit_flag != "ok"]
    warnings = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == len(flagged)
    with pytest.raises(ValueError, match="config hash"):
        jobs.attrition_fits(
            histories, lab, STUDIES, "kn_r2", LAB_MATERIAL, {"t_family": ORE_T_FAMILY}, "x", outputs, LOG
        )


def fake_history(sigma_n_pa: float) -> ShearHistory:
    """A shear history held at ``sigma_n_pa`` (every array of :data:`HISTORY_UNITS`, 5 samples)."""
    values = {name: np.linspace(1.0, 2.0, 5) for name in HISTORY_UNITS}
    values |= {
        "step": np.arange(5) * 100,
        "particle_id": np.arange(3),
        "radius_m": np.ones(3),
        "mass_kg": np.ones(3),
    }
    values |= {
        "slip_work_j": np.ones((5, 3)),
        "sigma_n_pa": np.full(5, sigma_n_pa),
        "tau_pa": np.full(5, -0.4),
    }
    return ShearHistory(**values, gravity_work_j=-1e-7)


@pytest.fixture
def stand_in(monkeypatch, tmp_path):
    """The shear run's LIGGGHTS run and dump reading replaced; returns what was asked of them."""
    asked = {}

    def run_shear(setup, sigma, gap, workdir, log_path, ranks):
        asked["run"] = (sigma, gap, workdir, log_path.name, ranks)
        (workdir / "post").mkdir()
        return SimpleNamespace(steps=1000, wall_time_s=2.5, atom_steps_per_s=4e5)

    def read_shear_run(setup, workdir, start_step):
        asked["read"] = start_step
        return asked["history"]

    monkeypatch.setattr(jobs, "run_shear", run_shear)
    monkeypatch.setattr(jobs, "read_shear_run", read_shear_run)
    monkeypatch.setattr(jobs, "check_shear_run", lambda history, setup: {"unaccounted_j": 0.0})
    (tmp_path / "compact.json").write_text(json.dumps({"gap_m": 0.0123, "restart_step": 4500}))
    return asked


def test_shear_run_writes_the_history_and_summary_and_removes_the_dumps(tmp_path, stand_in, caplog):
    dem = dem_params(cell_config())
    stand_in["history"] = fake_history(24800.0 * 1.01)
    outputs = {"history": tmp_path / "history.h5", "summary": tmp_path / "shear.json"}
    with caplog.at_level(logging.INFO, logger=LOG.name):
        summary = jobs.shear_run(
            dem,
            "24800",
            tmp_path / "compacted.restart",
            tmp_path / "compact.json",
            outputs,
            "hh",
            Launch(1),
            LOG,
        )
    assert (
        stand_in["run"] == (24800.0, 0.0123, tmp_path, "shear.liggghts.log", 1) and stand_in["read"] == 4500
    )
    assert not (tmp_path / "post").exists()
    assert "LIGGGHTS on 1 MPI rank(s) (launcher mpirun)" in caplog.text
    assert summary == json.loads(outputs["summary"].read_text())
    assert summary["servo_error"] == pytest.approx(0.01) and summary["tau_over_sigma"] > 0.0
    arrays, attrs = read_history(outputs["history"], expected_hash="hh")
    assert attrs["sigma_n_target_pa"] == 24800.0 and attrs["start_step"] == 4500
    expected = {f.name for f in dataclasses.fields(ShearHistory)} - {"gravity_work_j"}
    assert set(arrays) == expected


def test_shear_run_refuses_a_servo_that_missed_its_stress(tmp_path, stand_in):
    stand_in["history"] = fake_history(24800.0 * 1.2)
    outputs = {"history": tmp_path / "history.h5", "summary": tmp_path / "shear.json"}
    with pytest.raises(ValueError, match="servo held mean sigma_N"):
        jobs.shear_run(
            dem_params(cell_config()),
            24800.0,
            tmp_path / "r",
            tmp_path / "compact.json",
            outputs,
            "h",
            Launch(1),
            LOG,
        )
    assert not outputs["summary"].exists()
