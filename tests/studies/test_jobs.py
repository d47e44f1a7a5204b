"""The studies' workflow jobs on a fake DEM draw and synthetic shear histories: the uncertainty study
writes its tables and its sampled model at the config values agrees with the workflow's PSDs; the ξ
back-analysis records its sievings; the speed-against-accuracy jobs write a table per setting."""

from __future__ import annotations

import json
import logging
from types import SimpleNamespace

import pandas as pd
import pytest
from snakemake.iocontainers import Namedlist

from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import file_record
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.measured import write_measured_psd
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.rule_params import hybrid_config, hybrid_params
from cavefrag.hybrid.synthetic import synthetic_sieving
from cavefrag.studies import jobs
from cavefrag.studies.rule_params import backanalysis_params, model_params
from cavefrag.studies.settings import KNOBS, study_settings
from cavefrag.studies.uncertainty.study import SENSITIVITY_OUTPUTS, model_config
from tests.hybrid.sectors import default_config, run_workflow
from tests.shear_cell.synthetic_histories import write_synthetic_history
from tests.studies.mines import BACKANALYSIS

LOG = logging.getLogger("cavefrag.tests")
TABLES = ("bands", "statistics", "sensitivity", "summary")


@pytest.fixture(scope="module")
def dem_mine(tmp_path_factory):
    """The default mine's hybrid stages and circuit on a fake DEM draw."""
    return run_workflow(default_config(), tmp_path_factory.mktemp("dem"))


def run_uncertainty(made, folder, tables=TABLES, **sources):
    """The job with its outputs as Snakemake hands them over (a Namedlist: ``in`` looks at the paths)."""
    cfg = model_config(SimpleNamespace(**model_params(made.cfg)))
    cfg["uncertainty"] = {**cfg["uncertainty"], "samples": 16}
    stages = [*CAVE_STAGES, *made.circuit]
    outputs = Namedlist(fromdict={name: folder / f"{name}.out" for name in tables})
    run = jobs.uncertainty(
        cfg, made.windows, made.stage_csvs(stages), stages, "Test mine", outputs, LOG, **sources
    )
    return run, outputs


def test_uncertainty_tables_and_its_model_at_the_config_against_the_workflow(dem_mine, tmp_path, caplog):
    backanalysis = tmp_path / "xi_backanalysis.json"
    backanalysis.write_text(json.dumps(BACKANALYSIS))
    with caplog.at_level(logging.INFO, logger=LOG.name):
        run, outputs = run_uncertainty(
            dem_mine,
            tmp_path,
            (*TABLES, "drawpoint_bands"),
            histories=dem_mine.histories,
            draw_log=dem_mine.draw_log,
            backanalysis_json=backanalysis,
        )
    summary = json.loads(outputs["summary"].read_text())
    assert summary == json.loads(json.dumps(run.summary)) and summary["xi"]["xi"] == 0.05
    assert summary["base_samples"] == 16 and run.chart_title == "Test mine: Sobol indices (16 base samples)"
    # the sampled model at the config values reproduces the workflow's PSDs, stage by stage (binning only)
    gaps = summary["sampled_model_at_config_vs_workflow_max_passing_pp"]
    assert list(gaps) == [*CAVE_STAGES, *dem_mine.circuit] and max(gaps.values()) < 1e-3
    statistics = pd.read_csv(outputs["statistics"])
    assert list(statistics.window.unique()) == dem_mine.windows
    assert pd.read_csv(outputs["sensitivity"]).equals(run.sensitivity)
    assert len(pd.read_csv(outputs["bands"])) > 0
    bands = pd.read_csv(outputs["drawpoint_bands"])  # both drawpoints of the fake draw, every window
    assert len(bands) == 2 * len(dem_mine.windows) and (bands["p80_m_p05"] < bands["p80_m_p95"]).all()
    for stage, statistic in SENSITIVITY_OUTPUTS:
        assert f"{stage} {statistic} dominated by" in caplog.text
    assert "uncertainty done in" in caplog.text and summary["headline"] in caplog.text


def test_uncertainty_of_a_nominal_cave_needs_no_histories(tmp_path):
    made = run_workflow(default_config(loading="nominal"), tmp_path / "mine")
    run, outputs = run_uncertainty(made, tmp_path)
    gaps = run.summary["sampled_model_at_config_vs_workflow_max_passing_pp"]
    assert max(gaps.values()) < 1e-3 and all(outputs[name].exists() for name in TABLES)


def test_xi_backanalysis_records_its_sievings_and_the_generating_xi(dem_mine, tmp_path, caplog):
    cfg = dem_mine.cfg
    grid, primary = read_psd_csv(dem_mine.primary)
    sector = DrawnSector.from_files(
        dem_mine.histories, dem_mine.draw_log, grid, primary, cfg["mine"], cfg["cave"]
    )
    measured = []
    for window, sieving in synthetic_sieving(
        sector,
        hybrid_config(**hybrid_params(cfg, dem=True)),
        cfg["primary_psd"],
        cfg["measured"]["synthetic"],
    ):
        measured.append(tmp_path / f"synthetic_{window}.csv")
        write_measured_psd(measured[-1], sieving.sizes_m, sieving.passing, sieving.comments)
    fit_json = tmp_path / "fit.json"
    with caplog.at_level(logging.INFO, logger=LOG.name):
        result = jobs.xi_backanalysis(
            model_config(SimpleNamespace(**backanalysis_params(cfg))),
            dem_mine.windows,
            dem_mine.histories,
            dem_mine.draw_log,
            measured,
            dem_mine.windows,
            cfg["measured"]["xi_bounds"],
            [],
            cfg["measured"]["synthetic"],
            fit_json,
            LOG,
        )
    assert json.loads(fit_json.read_text()) == json.loads(json.dumps(result))
    assert result["windows"] == dem_mine.windows and result["measured_synthetic"] == [True, True]
    assert result["measured_files"] == [file_record(path) for path in measured]
    assert result["generating_xi"] == cfg["measured"]["synthetic"]["xi"] and result["priors"] == {}
    assert "least squares on passing, ξ alone (before)" in caplog.text


def test_speed_accuracy_shear_has_a_row_per_setting_against_its_knob_reference(tmp_path, caplog):
    cfg = default_config()
    settings = [s for s in study_settings(cfg, "shear_cell") if s.knob == "particles"]
    histories, benchmarks = [], []
    for k in range(len(settings)):
        histories.append(write_synthetic_history(tmp_path / f"h{k}.h5", 24800.0, f"hash{k}", seed=k))
        benchmarks.append(tmp_path / f"b{k}.tsv")
        benchmarks[-1].write_text(f"s\th:m:s\n{10.0 * (k + 1)}\t0:00:10\n")
    outputs = {"table": tmp_path / "shear_cell.csv", "chart": tmp_path / "shear_cell.png"}

    def study(hashes: list[str]):
        return jobs.speed_accuracy_shear(
            settings, histories, hashes, benchmarks, benchmarks, 0.1, 1500.0, "kn_r2",
            cfg["speed_accuracy"]["budget"], outputs, LOG,
        )  # fmt: skip

    with caplog.at_level(logging.INFO, logger=LOG.name):
        table = study([f"hash{k}" for k in range(len(settings))])
    assert len(table) == len(settings) and outputs["chart"].exists()
    assert table["wall_time_s"].tolist() == [20.0 * (k + 1) for k in range(len(settings))]
    assert table.loc[table.is_reference, "omega_hat_error"].tolist() == [0.0]
    assert caplog.text.count("particles~") == len(settings)
    with pytest.raises(ValueError, match="config hash"):
        study(["other"] * len(settings))


def test_speed_accuracy_comminution_has_a_row_per_knob_value(dem_mine, tmp_path):
    cfg = dem_mine.cfg
    outputs = {"table": tmp_path / "comminution.csv", "chart": tmp_path / "comminution.png"}
    table = jobs.speed_accuracy_comminution(
        hybrid_config(**hybrid_params(cfg, dem=True)),
        dem_mine.primary,
        dem_mine.histories,
        dem_mine.draw_log,
        None,
        cfg["size_classes"],
        cfg["primary_psd"],
        {"size_ratio": [2.0], "energy_bins": [8]},
        cfg["speed_accuracy"]["budget"],
        outputs,
        LOG,
    )
    assert set(table.knob) == set(KNOBS["comminution"]) and outputs["chart"].exists()
    assert pd.read_csv(outputs["table"])["knob"].tolist() == table["knob"].tolist()
    assert jobs.knob_labels("comminution") == {k: spec.label for k, spec in KNOBS["comminution"].items()}
