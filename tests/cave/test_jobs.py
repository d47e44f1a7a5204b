"""The cave DEM rules' jobs (``cavefrag.cave.jobs``) around stand-ins for the LIGGGHTS runs: what each
writes (keys in order, the run's key last), what it logs, the ranks it refuses, and the calibration's
record and clean-up."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import pytest

from cavefrag.cave import jobs
from cavefrag.cave.isolated_draw import isolated_draw_params
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config
from cavefrag.liggghts.runner import Launch

REPO = Path(__file__).resolve().parents[2]
LOG = logging.getLogger("cavefrag.tests.jobs")
STATE = {
    "kinetic_energy_ratio": 2.5e-7,
    "elements": 1000,
    "fill_elements": 1100,
    "trimmed_elements": 150,
    "top_up_layers": 2,
    "base_stress_pa": 1.25e6,
    "overburden_pa": 1.5e6,
    "wall_share": 0.125,
    "wall_time_s": 10.0,
}
DRAWN = {"drawn_kg_liggghts": 5.0e4, "events": 40, "wall_time_s": 30.0, "atom_steps_per_s": 2.0e5}


@pytest.fixture(scope="module")
def cfg() -> dict:
    return load_config(REPO / "config" / "ci.yaml")


@pytest.fixture
def runs(monkeypatch) -> list[tuple]:
    """Stand-ins for run_settle and run_draw that record their calls and return copies of the results."""
    calls: list[tuple] = []

    def settle(setup, workdir, log_path, ranks=1):
        calls.append(("settle", Path(workdir), Path(log_path), ranks))
        return dict(STATE)

    def draw(setup, settle_dir, workdir, log_path, ranks=1):
        calls.append(("draw", Path(settle_dir), Path(workdir), Path(log_path), ranks))
        for folder in jobs.MEASURED_FOLDERS:
            (Path(workdir) / folder).mkdir(parents=True, exist_ok=True)
            (Path(workdir) / folder / "dump.bin").write_bytes(b"x")
        return dict(DRAWN)

    monkeypatch.setattr(jobs, "run_settle", settle)
    monkeypatch.setattr(jobs, "run_draw", draw)
    return calls


def test_settle_job_writes_the_state_with_its_key_last_and_logs_it(cfg, runs, tmp_path, caplog):
    caplog.set_level(logging.INFO, logger=LOG.name)
    restart, summary = tmp_path / "s" / "settled.restart", tmp_path / "s" / "settle.json"
    state = jobs.settle_job(
        settle_params(cfg), "abc123", restart, summary, tmp_path / "logs" / "settle.log", Launch(1), LOG
    )
    assert runs == [("settle", tmp_path / "s", tmp_path / "logs" / "settle.liggghts.log", 1)]
    written = json.loads(summary.read_text())
    assert written == state and list(written) == [*STATE, "config_hash"]
    assert written["config_hash"] == "abc123"
    messages = [r.getMessage() for r in caplog.records]
    assert messages[0].startswith("sector 1 x 1 drawpoints, 60 m column")
    assert messages[-2] == "LIGGGHTS on 1 MPI rank(s) (launcher mpirun)"
    # 1000 − 1100 + 150 topped up; walls 12.5 %
    assert messages[-1] == (
        "settled: 1000 elements (50 topped up in 2 layers, 150 above the column top removed), base stress "
        "1.25e+06 Pa, overburden 1.5e+06 Pa (walls carry 12.5 %), KE 2.5e-07 m g H"
    )
    widened = CaveSetup.from_config(settle_params(cfg))
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert (widened.geometry.opening_m > widened.mine_opening_m) == bool(warnings)


def test_settle_job_refuses_other_ranks_before_running(cfg, runs, tmp_path):
    with pytest.raises(ValueError, match=r"cave\.dem\.ranks"):
        jobs.settle_job(settle_params(cfg), "h", tmp_path / "r", tmp_path / "s.json", tmp_path / "l.log",
                        Launch(2), LOG)  # fmt: skip
    assert runs == [] and not (tmp_path / "s.json").exists()


def test_draw_job_resumes_beside_the_restart_and_writes_its_summary(cfg, runs, tmp_path, caplog):
    caplog.set_level(logging.INFO, logger=LOG.name)
    summary = tmp_path / "settle" / "draw_x" / "draw.json"
    record = jobs.draw_job(
        settle_params(cfg),
        draw_params(cfg),
        "d1",
        tmp_path / "settle" / "settled.restart",
        summary,
        tmp_path / "draw.log",
        Launch(1),
        LOG,
    )
    assert runs == [("draw", tmp_path / "settle", summary.parent, tmp_path / "draw.liggghts.log", 1)]
    assert json.loads(summary.read_text()) == record == {**DRAWN, "config_hash": "d1"}
    assert caplog.records[-1].getMessage() == "drew 5e+04 kg in 40 events (30 s, 2e+05 atom-steps/s)"
    first = caplog.records[0].getMessage()
    assert first.startswith("drawing 5.11 months by constant rates (mean 9.131e+06 kg/month a drawpoint)")


def test_calibration_record_adds_the_run_after_the_measurement(cfg):
    iso = isolated_draw_params(cfg)
    setup = CaveSetup.from_config(iso["settle"], iso["draw"])
    record = jobs.calibration_record({"b_m": 2.0, "h0_m": -3.0}, setup, STATE, DRAWN, "k")
    assert list(record) == ["b_m", "h0_m", "config_hash", "elements", "drawn_kg", "events",
                            "settle_and_draw_wall_s", "side_m", "opening_m", "element_radius_m"]  # fmt: skip
    assert record["settle_and_draw_wall_s"] == 40.0 and record["side_m"] == 40.0
    without = jobs.calibration_record({}, setup, {"elements": 1}, DRAWN, "k")
    assert without["settle_and_draw_wall_s"] == 30.0  # a settle without its wall time counts 0


def test_clear_measured_frames_empties_the_dump_folders_only(tmp_path):
    for folder in (*jobs.MEASURED_FOLDERS, "meshes"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "a.bin").write_bytes(b"x")
    (tmp_path / "calibration.json").write_text("{}")
    jobs.clear_measured_frames(tmp_path)
    for folder in jobs.MEASURED_FOLDERS:
        assert (tmp_path / folder).is_dir() and not any((tmp_path / folder).iterdir())
    assert (tmp_path / "meshes" / "a.bin").exists() and (tmp_path / "calibration.json").exists()
    jobs.clear_measured_frames(tmp_path / "missing")  # nothing to clear is no error


def test_imz_job_settles_draws_measures_writes_and_clears(cfg, runs, tmp_path, monkeypatch, caplog):
    caplog.set_level(logging.INFO, logger=LOG.name)
    measured = {"b_m": 2.5, "b_block_se_m": 0.1, "b_blocks_m": [2.4, 2.6], "h0_m": -4.0, "r2": 0.98,
                "heights_fitted": 5}  # fmt: skip
    monkeypatch.setattr(jobs, "read_frames", lambda workdir, setup: ("months", "ids", "positions"))
    monkeypatch.setattr(jobs, "measure", lambda setup, *frames: dict(measured, frames=list(frames)))
    path = tmp_path / "imz" / "calibration.json"
    record = jobs.imz_job(isolated_draw_params(cfg), "i1", path, tmp_path / "imz.log", Launch(1), LOG)
    workdir = path.parent
    assert runs == [
        ("settle", workdir, tmp_path / "settle.liggghts.log", 1),
        ("draw", workdir, workdir, tmp_path / "imz.liggghts.log", 1),
    ]
    assert json.loads(path.read_text()) == record
    assert record["frames"] == ["months", "ids", "positions"] and record["config_hash"] == "i1"
    assert all(not any((workdir / f).iterdir()) for f in jobs.MEASURED_FOLDERS)
    assert caplog.records[-1].getMessage() == (
        "B = 2.5 m (± 0.1 m over 2 sub-windows), H0 = -4 m above the apex, R² 0.980 over 5 heights"
    )
