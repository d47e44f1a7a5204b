"""The jobs of the cave rules that read a draw (``cavefrag.cave.draw_jobs``), on small history files
written by the streaming accumulator: the histories summary, the compression block and the resolution
log, the section snapshots and the VTU."""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path

import meshio
import numpy as np
import pandas as pd
import pytest

from cavefrag.cave import draw_jobs
from cavefrag.cave.draw_log import DRAW_LOG_COLUMNS, DrawLog
from cavefrag.cave.energy_check import shear_work_against_gravity
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.resolution import compression_by_zone
from cavefrag.cave.schedule import DrawSchedule
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution.compression import HardinParameters, void_ratio_from_porosity
from cavefrag.comminution.psd_table import write_psd_csv
from cavefrag.config import load_config
from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from tests.cave.sheared_samples import PHI, accumulate, make_sample, scene, shuffled_samples

UNIT_RATE = DrawSchedule.constant([1.0], 1.0, 0.0)  # 1 kg/month: months = kg

REPO = Path(__file__).resolve().parents[2]
LOG = logging.getLogger("cavefrag.tests.draw_jobs")


@pytest.fixture(scope="module")
def cfg() -> dict:
    return load_config(REPO / "config" / "ci.yaml")


def draw_log(table: dict, rows: list[int]) -> DrawLog:
    """A draw log of the table's elements ``rows`` (their ids and masses), drawn at step 10."""
    frame = pd.DataFrame({c: np.zeros(len(rows)) for c in DRAW_LOG_COLUMNS})
    frame["id"] = table["id"][rows]
    frame["mass_kg"] = table["mass_kg"][rows]
    frame["step"] = 10
    return DrawLog(frame, UNIT_RATE)


def fake_table() -> dict[str, np.ndarray]:
    """Three elements: masses 1, 2, 3 kg, each dropped 1, 2, 3 m; R = 1 m; ∫p dΓ = 0, 10, 20 Pa."""
    return {
        "id": np.array([4, 5, 6]),
        "mass_kg": np.array([1.0, 2.0, 3.0]),
        "radius_m": np.ones(3),
        "first_position_m": np.column_stack([np.zeros(3), np.zeros(3), [10.0, 10.0, 10.0]]),
        "last_position_m": np.column_stack([np.zeros(3), np.zeros(3), [9.0, 8.0, 7.0]]),
        "stress_gamma_pa": np.array([0.0, 10.0, 20.0]),
    }


def test_histories_summary_counts_the_draw_and_bounds_its_energy_over_the_drawn(cfg):
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    table = fake_table()
    draw = {"drawn_kg_liggghts": 5.0, "atom_steps_per_s": 7.0, "wall_time_s": 8.0}
    inertial = {"median": 1e-4, "p90": 2e-4, "max": 3e-4, "n": 9}
    log = draw_log(table, [1, 2])
    summary = draw_jobs.histories_summary(setup, draw, log, table, [0, 5, 9], inertial, 0.5)
    assert list(summary)[:5] == ["frames", "elements_sampled", "elements_drawn", "drawn_ids_unique",
                                 "drawn_ids_in_histories"]  # fmt: skip
    assert (summary["frames"], summary["elements_sampled"], summary["elements_drawn"]) == (3, 3, 2)
    assert summary["drawn_ids_unique"] and summary["drawn_ids_in_histories"]
    assert summary["drawn_kg"] == 5.0 and summary["drawn_kg_liggghts"] == 5.0
    assert summary["inertial_number_shearing"] == inertial and summary["draw_wall_time_s"] == 8.0
    assert summary["timestep_fraction_of_critical"]["linear contact time"] == pytest.approx(0.05)
    bound = summary["energy_bound"]
    # drawn: 2 kg × 2 m + 3 kg × 3 m over 5 kg
    assert bound["drawn_gravity_release_j_per_kg"] == pytest.approx(13.0 * STANDARD_GRAVITY_M_S2 / 5.0)
    volume = 4.0 / 3.0 * math.pi / 0.5
    assert bound["drawn_continuum_shear_work_j_per_kg"] == pytest.approx(30.0 * volume / 5.0)
    twice = draw_jobs.histories_summary(setup, draw, draw_log(table, [1, 1]), table, [], inertial, 0.5)
    assert not twice["drawn_ids_unique"] and twice["drawn_ids_in_histories"]
    unknown = draw_log(table, [0, 1])
    unknown.table.loc[1, "id"] = 99
    outside = draw_jobs.histories_summary(setup, draw, unknown, table, [], inertial, 0.5)
    assert not outside["drawn_ids_in_histories"]


def test_histories_job_writes_the_log_and_the_summary_of_the_file(cfg, tmp_path, monkeypatch, caplog):
    caplog.set_level(logging.INFO, logger=LOG.name)
    histories = tmp_path / "h" / "histories.h5"
    calls, tables = [], []

    def build(setup, workdir, path, thresholds, neighbours, config_hash, strain_interval_months=0.0):
        calls.append((Path(workdir), Path(path), neighbours, config_hash, strain_interval_months))
        tables.append(accumulate(path, shuffled_samples()))
        return draw_log(tables[0], [0, 3]), tables[0], [0, 100, 200]

    monkeypatch.setattr(draw_jobs, "build_histories", build)
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "draw.json").write_text(
        json.dumps({"drawn_kg_liggghts": 1.0, "atom_steps_per_s": 2.0, "wall_time_s": 3.0})
    )
    zones = dict(cfg["cave"]["zones"])
    record = draw_jobs.histories_job(
        settle_params(cfg), draw_params(cfg), zones, "hh", tmp_path / "d" / "draw.json", histories,
        tmp_path / "h" / "draw_log.csv", tmp_path / "h" / "histories.json", LOG,
    )  # fmt: skip
    zone_keys = (zones["strain_neighbours"], "hh", zones["strain_interval_months"])
    assert calls == [(tmp_path / "d", histories, *zone_keys)]
    assert json.loads((tmp_path / "h" / "histories.json").read_text()) == json.loads(json.dumps(record))
    assert len(pd.read_csv(tmp_path / "h" / "draw_log.csv")) == 2
    assert record["frames"] == 3 and record["elements_drawn"] == 2
    assert record["inertial_number_shearing"]["n"] > 0
    assert caplog.records[-1].getMessage() == f"histories: {record}"
    drawn = np.isin(tables[0]["id"], tables[0]["id"][[0, 3]])
    assert record["energy_bound"] == shear_work_against_gravity(tables[0], PHI, drawn)  # the file's φ


def test_compression_block_clips_tension_and_covers_every_source(cfg):
    rng = np.random.default_rng(2)
    months = {f"months_{z}": rng.uniform(0.0, 1.0, 6) for z in ("plug", "shearing", "stagnant")}
    stress = np.array([-1e5, 2e6, 3e6, 4e6, 5e6, -2e6])
    source = {"mass_kg": np.arange(1.0, 7.0), "max_interval_mean_stress_pa": stress, **months}
    block = draw_jobs.compression_block(
        {"drawn": pd.DataFrame(source), "sector": source}, cfg["mine"]["bulk_porosity"], cfg["ore"]["hardin"]
    )
    expected = compression_by_zone(
        source["mass_kg"],
        months,
        np.maximum(stress, 0.0),
        void_ratio_from_porosity(cfg["mine"]["bulk_porosity"]),
        HardinParameters.from_config(cfg["ore"]["hardin"]),
    )
    assert list(block) == ["drawn", "sector"] and block["drawn"] == block["sector"] == expected


def test_log_resolution_logs_widths_and_warnings(caplog):
    caplog.set_level(logging.INFO, logger=LOG.name)
    row = {"height_above_apex_m": 6.0, "dem_m": 12.5, "rule_element_m": 8.0, "rule_d50_m": 4.0,
           "ratio_to_rule_element": 1.6, "ratio_to_rule_d50": 3.1}  # fmt: skip
    block = {"compression": {"drawn": {}}, "imz_width": [row], "stagnant_share": 0.01,
             "stagnant_zones": False, "resolvable_spacing_m": 14.0, "spacing_m": 15.0,
             "warnings": ["too wide"]}  # fmt: skip
    draw_jobs.log_resolution(LOG, block)
    messages = [(r.levelno, r.getMessage()) for r in caplog.records]
    assert messages[1] == (
        logging.INFO,
        "IMZ width 6 m above the apex: DEM 12.5 m, rule 8 m (element d) and 4 m (mine d50): "
        "ratio 1.6 and 3.1",
    )
    assert messages[2][1] == (
        "stagnant share 0.010 (stagnant zones: False); resolvable spacing 14 m, layout 15 m"
    )
    assert messages[-1] == (logging.WARNING, "resolution: too wide")


def test_resolution_job_writes_the_block_with_the_compression_last(cfg, tmp_path, grid, primary):
    table = accumulate(tmp_path / "h.h5", shuffled_samples())
    (tmp_path / "calibration.json").write_text(json.dumps({"b_m": 2.0, "h0_m": -5.0, "b_block_se_m": 0.1}))
    write_psd_csv(tmp_path / "primary.csv", grid, primary)
    drawn = {k: table[k] for k in ("mass_kg", "months_plug", "months_shearing", "months_stagnant")}
    pd.DataFrame({**drawn, "max_interval_mean_stress_pa": table["max_interval_mean_stress_pa"]}).to_csv(
        tmp_path / "drawn.csv", index=False
    )
    calibration, block = draw_jobs.resolution_job(
        tmp_path / "calibration.json", tmp_path / "h.h5", tmp_path / "primary.csv", tmp_path / "drawn.csv",
        settle_params(cfg), cfg["ore"]["hardin"], cfg["mine"]["bulk_porosity"], tmp_path / "r.json", LOG,
    )  # fmt: skip
    assert calibration == {"b_m": 2.0, "h0_m": -5.0, "b_block_se_m": 0.1}
    assert list(block)[-3:] == ["resolved", "warnings", "compression"]
    assert json.loads((tmp_path / "r.json").read_text()) == block
    assert block["compression"]["drawn"] == block["compression"]["sector"]  # every element was drawn here
    assert block["stagnant_share"] == 0.0  # the affine shear keeps every element shearing


def test_section_snapshots_are_the_last_sample_and_the_last_zoned_one(tmp_path):
    ids, radius, positions, _, _ = scene()
    later = np.arange(10, len(ids))  # ten elements drawn before the last sample
    samples = [make_sample(0.0, ids, positions[0], radius, 1e6),
               make_sample(1.5, ids, positions[1], radius, 2e6),
               make_sample(1.5, ids, positions[2], radius, 3e6, rows=later)]  # fmt: skip
    path = tmp_path / "h.h5"
    table = accumulate(path, samples)
    last, zoned = draw_jobs.section_snapshots(path)  # zones: −1, shearing, −1 (a zero-month interval)
    assert len(last.radius_m) == len(later) and len(zoned.radius_m) == len(ids)
    assert list(zoned.values) == ["zone"] and np.all(zoned.values["zone"] == 1)
    assert list(last.values) == ["shear_strain", "stress_gamma_pa", "max_octahedral_stress_pa",
                                 "mean_stress_pa", "entry_month", "months_shearing",
                                 "months_stagnant"]  # fmt: skip
    np.testing.assert_array_equal(last.positions_m, positions[2][later])
    np.testing.assert_array_equal(last.radius_m, radius[later])  # looked up by id in the sorted table
    row = {int(i): k for k, i in enumerate(table["id"])}
    rows = [row[int(i)] for i in ids[later]]
    np.testing.assert_array_equal(last.values["shear_strain"], table["gamma"][rows])
    np.testing.assert_allclose(last.values["mean_stress_pa"], 3e6, rtol=1e-12)
    out = tmp_path / "e.vtu"
    assert draw_jobs.sections_job(path, out)[0].month == last.month
    mesh = meshio.read(out)
    assert len(mesh.points) == len(later) and set(last.values) <= set(mesh.point_data)


def test_section_snapshots_need_a_sample_that_closes_a_strain_interval(tmp_path):
    ids, radius, positions, _, _ = scene()
    path = tmp_path / "one.h5"
    accumulate(path, [make_sample(0.0, ids, positions[0], radius, 1e6)])
    with pytest.raises(ValueError, match="no sample closes a strain interval"):
        draw_jobs.section_snapshots(path)
