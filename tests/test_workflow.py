"""Real Snakemake runs, from the root of a copy of the repository exactly as the README runs them.

The CI run is `snakemake --cores 2 --configfile config/ci.yaml` (an overlay whose `base:` is the
default mine); other mines are given alone, further overlays as more files after --configfile.
Dry runs (`-n`) on the finished CI run check that an edit re-runs only the rules it touches.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest
import yaml

from cavefrag.cave import imz
from cavefrag.cave.history_file import read_element_table
from cavefrag.cave.resolution import stagnant_share
from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.config import load_config
from cavefrag.core.hashing import config_hash
from cavefrag.hybrid.windows import reporting_windows
from cavefrag.shear_cell.setup import dem_params
from tests.workflow_runs import BASE, CI, REPO, SNAKEMAKE, planned_jobs, repo_copy, snakemake, write_overlay

DEM_RULES = {"shear_compact", "shear_run", "cave_settle", "cave_draw", "cave_histories", "cave_imz"}
CAVE_DEM_RULES = {"cave_settle", "cave_draw", "cave_histories", "cave_imz"}
pytestmark = pytest.mark.workflow


def windows(cfg: dict) -> list[str]:
    return [w.label for w in reporting_windows(cfg["mine"]["report_months"])]


def stage_names(cfg: dict) -> list[str]:
    """The stages after the primary PSD, each with one PSD per reporting window."""
    return ["cave_impact", "cave_shear", "drawpoint", *(d["name"] for d in cfg["circuit"]["devices"])]


@pytest.fixture(scope="module")
def ci_root(tmp_path_factory) -> Path:
    root = repo_copy(tmp_path_factory.mktemp("ci_repo"))
    done = snakemake(root, "--cores", "2")
    assert done.returncode == 0, done.stderr[-3000:]
    return root


@pytest.fixture(scope="module")
def ci_results(ci_root) -> tuple[Path, dict]:
    return ci_root / "results" / "ci", load_config(REPO / CI)


def test_every_stage_csv_is_a_normalised_psd_getting_finer(ci_results):
    results, cfg = ci_results
    _, primary = read_psd_csv(results / "psd" / "primary.csv")
    for window in windows(cfg):
        previous = primary
        for stage in stage_names(cfg):
            _, retained = read_psd_csv(results / "psd" / f"{stage}_{window}.csv")  # sum = 1, ≥ 0
            assert retained.sum() == pytest.approx(1.0, abs=1e-12)
            # every stage only breaks rock: passing never decreases
            assert np.all(psd.passing(retained) >= psd.passing(previous) - 1e-12), (window, stage)
            previous = retained
        _, sag = read_psd_csv(results / "psd" / f"sag_feed_{window}.csv")
        assert np.array_equal(sag, previous)


def test_summary_matches_the_csvs(ci_results):
    results, cfg = ci_results
    summary = json.loads((results / "summary.json").read_text())
    assert list(summary["windows"]) == windows(cfg)
    for window in windows(cfg):
        assert list(summary["windows"][window]) == [*stage_names(cfg), "sag_feed"]
        for stage in stage_names(cfg):
            grid, retained = read_psd_csv(results / "psd" / f"{stage}_{window}.csv")
            stats, errors = summary["windows"][window][stage], summary["errors"][window][stage]
            # each figure is the CSV's, rounded to the digit of its error (3 digits where it has none)
            p80, p80_error = psd.size_at_passing(grid, retained, 0.8), errors["p80_m"]["error"]
            assert stats["p80_m"] == pytest.approx(p80, abs=p80_error or 5e-3 * p80)
            assert 0.0 < p80_error < 0.05 * p80
            assert stats["p50_m"] < stats["p80_m"]
            oversize = 100.0 * (1.0 - psd.passing_at(grid, retained, cfg["cave"]["oversize_m"]))
            tolerance = errors["percent_oversize"]["error"] or 0.005 * oversize + 0.01
            assert stats["percent_oversize"] == pytest.approx(oversize, abs=tolerance)
    last = summary["windows"][windows(cfg)[-1]]
    assert summary["sag_feed"]["p80_m"] < last["drawpoint"]["p80_m"] < summary["primary"]["p80_m"]
    assert summary["sag_feed"]["percent_below_1mm"] > summary["primary"]["percent_below_1mm"]


def test_summary_says_what_the_dem_resolves_of_the_layout_and_warns(ci_results, ci_root):
    """The isolated-draw calibration (real LIGGGHTS) gives B and H0; the summary's widths are its kinematic
    widths and the rule's; the CI layout (15 m spacing, 3 m elements) is below the resolvable spacing, so
    the warning is in the summary and in the logs of both rules."""
    results, cfg = ci_results
    summary = json.loads((results / "summary.json").read_text())
    block = summary["resolution"]
    assert block == json.loads((results / "cave" / "resolution.json").read_text())
    (calibration_path,) = (ci_root / "results" / "cave").glob("imz_*/calibration.json")
    calibration = json.loads(calibration_path.read_text())
    b, h0, d = calibration["b_m"], calibration["h0_m"], 2.0 * cfg["cave"]["sector"]["element_radius_m"]
    assert 0.5 < b / d < 1.5  # 0.8-1.0 d at R = 1.5 m in benchmarks/results/cave_kinematics.md
    # the measured profiles follow the kinematic line they were fitted to
    used = [p for p in calibration["profiles"] if p["used"]]
    assert len(used) >= 3
    for p in used:
        assert p["sigma2_m2"] == pytest.approx(2.0 * b * (p["height_m"] - h0), rel=0.15)
    for row in block["imz_width"]:
        h = row["height_above_apex_m"]
        assert row["dem_m"] == pytest.approx(float(imz.kinematic_width_m(b, h0, h)), rel=0.02)
        assert row["rule_d50_m"] == pytest.approx(3.42 * math.sqrt(h * block["primary_d50_m"]), abs=0.06)
        assert row["ratio_to_rule_d50"] > row["ratio_to_rule_element"] > 1.0
    assert block["resolvable_spacing_m"] == pytest.approx(float(imz.kinematic_width_m(b, h0, 0.0)), rel=0.02)
    # the stagnant share is the histories' own mass-weighted zone months
    (histories,) = (ci_root / "results" / "cave").glob("settle_*/draw_*/histories_*/histories.h5")
    table = read_element_table(histories)
    expected = stagnant_share(table["mass_kg"], {k: table[k] for k in table if k.startswith("months_")})
    assert block["stagnant_share"] == pytest.approx(expected, abs=5e-4)
    assert block["spacing_m"] < block["resolvable_spacing_m"] and block["resolved"] is False
    assert "below what the DEM resolves" in block["warnings"][0]
    for rule in ("cave_resolution", "cave_to_mill"):
        log = f"logs/{cfg['mine']['name']}/{rule}.log"
        assert "below what the DEM resolves" in (ci_root / log).read_text(), log


def test_the_warm_up_draws_one_column_before_month_0_so_the_windows_see_a_mature_cave(ci_results):
    """cave.draw.warm_up_columns = 1: a column's mass is drawn before month 0 and not reported; what
    the windows then draw came down the whole column (complete history), not the settled fill."""
    results, cfg = ci_results
    energies = json.loads((results / "cave_energies.json").read_text())
    sector, mine = cfg["cave"]["sector"], cfg["mine"]
    column_kg = (
        sector["drawpoints_x"] * sector["spacing_x_m"] * sector["drawpoints_y"] * sector["spacing_y_m"]
        * sector["column_height_m"] * mine["rock_density_kg_m3"] * (1.0 - mine["bulk_porosity"])
    )  # fmt: skip
    assert energies["warm_up"]["drawn_kg"] == pytest.approx(column_kg, rel=0.05)  # + the last event's
    assert energies["mass_check"]["relative_difference_windows_vs_elements"] < 1e-12
    assert energies["mass_check"]["relative_difference_log_vs_elements"] < 1e-12
    for window in windows(cfg):
        assert energies["per_window"][window]["complete_history_mass_fraction"] > 0.9, window
    drawn = pd.read_csv(results / "cave" / "drawn_elements.csv")
    assert drawn["month"].min() >= 0.0 and drawn["month"].max() < max(mine["report_months"])


def test_back_analysis_recovers_the_synthetic_xi_or_says_it_cannot(ci_results):
    results, cfg = ci_results
    fit = json.loads((results / "xi_backanalysis.json").read_text())
    assert fit["generating_xi"] == cfg["measured"]["synthetic"]["xi"]
    assert all(fit["measured_synthetic"])
    # ξ = 0.05 of the slip work measured in 2 months of a 60 m column breaks little: the interval may
    # stay open at an end, and the message must say so; a closed end must hold the generating ξ
    low, high = fit["interval_low"], fit["interval_high"]
    if low is None or high is None:
        assert "open" in fit["message"], fit["message"]
    assert (low is None or low <= fit["generating_xi"]) and (high is None or fit["generating_xi"] <= high)
    for record in fit["measured_files"]:
        assert record["path"].startswith("results/ci/measured/synthetic_drawpoint_")
        assert len(record["sha256"]) == 64


@pytest.mark.parametrize(
    "chart",
    [
        "cave_to_mill",
        "drawpoint_vs_time",
        "xi_backanalysis",
        "section_shear_strain",
        "section_octahedral_stress",
        "section_flow_zones",
        "sensitivity",
        "imz_width",
        "forecast_heatmap",
        "drawpoint_psds",
    ],
)
def test_chart_is_a_real_png(ci_results, chart):
    results, _ = ci_results
    image = matplotlib.image.imread(results / "charts" / f"{chart}.png")
    assert image.shape[0] > 400 and image.shape[1] > 600
    assert image[..., :3].std() > 0.05  # not a blank canvas


def test_vtu_holds_every_element_of_the_last_sample(ci_results):
    import meshio

    results, _ = ci_results
    mesh = meshio.read(results / "vtu" / "elements_end_of_draw.vtu")
    assert len(mesh.points) > 100
    assert np.all(mesh.point_data["shear_strain"] >= 0.0) and np.all(mesh.point_data["radius_m"] > 0.0)


def test_the_overlay_run_saw_exactly_what_load_config_gives(ci_results):
    results, cfg = ci_results
    assert yaml.safe_load((results / "config_used.yaml").read_text()) == cfg
    grid, _ = read_psd_csv(results / "psd" / "primary.csv")
    assert grid.upper_m[0] == cfg["size_classes"]["top_m"] == 5.0  # from the base file
    assert grid.upper_m[0] / grid.upper_m[1] == pytest.approx(2.0)  # from the overlay


def test_the_forecast_draws_each_windows_tonnes_and_its_sag_feed_is_the_workflows(ci_results):
    """Per drawpoint and period (docs/forecast.md): a period's tonnes add up to the window's drawn mass
    (to the 3 digits written), and the SAG-feed row of a period is the summary of its PSD file."""
    results, cfg = ci_results
    table = pd.read_csv(results / "forecast" / "drawpoints.csv")
    masses = json.loads((results / "cave_energies.json").read_text())["window_mass_kg"]
    assert table["period"].unique().tolist() == windows(cfg)
    for label, mass_kg in zip(windows(cfg), masses, strict=True):
        rows = table[table["period"] == label]
        assert rows["tonnes_t"].sum() == pytest.approx(mass_kg / 1000.0, rel=5e-3)
        assert (rows["oversize_t"] <= rows["tonnes_t"]).all()
    summary = json.loads((results / "summary.json").read_text())
    feed = pd.read_csv(results / "forecast" / "sag_feed.csv").set_index("period")
    for label in windows(cfg):
        p80 = summary["windows"][label]["sag_feed"]["p80_m"]
        assert feed.loc[label, "p80_m"] == pytest.approx(p80, rel=5e-3)


# -- a mine file stands on its own (never merged with config/config.yaml) -------------------------


def mine_file(root: Path, name: str, drop: tuple[str, ...] = (), **sections) -> str:
    """A mine file in ``root``: config/mines/shallow_weak.yaml (nominal cave loading) minus ``drop``
    sections, plus ``sections``."""
    data = yaml.safe_load((REPO / "config" / "mines" / "shallow_weak.yaml").read_text())
    data["cave"]["loading"] = "nominal"  # these tests are about the config, not the cave DEM
    for key in drop:
        data.pop(key)
    data.update(sections)
    return write_overlay(root, name, data)


def test_two_mines_share_the_dem_runs_but_never_overwrite_each_others_studies(ci_root):
    studies = {"study_xi": {"xi": [0.002, 0.02]}}
    spec = {"base": CI, "mine": {"name": "other"}, "shear_cell": studies}
    other = write_overlay(ci_root, "other.yaml", spec)
    done = snakemake(ci_root, "results/other/shear_cell/xi_b.json", "--cores", "2", configfiles=(other,))
    jobs = re.findall(r"^(?:local)?rule (\w+):", done.stdout + done.stderr, re.M)
    assert done.returncode == 0 and "attrition_fits" in jobs and not DEM_RULES & set(jobs), done.stderr[
        -2000:
    ]
    ours = pd.read_csv(ci_root / "results" / "other" / "shear_cell" / "attrition_fits.csv")
    ci = pd.read_csv(ci_root / "results" / "ci" / "shear_cell" / "attrition_fits.csv")
    assert sorted(ours[ours.study == "xi"].xi) == [0.002, 0.02]
    assert sorted(ci[ci.study == "xi"].xi) == [0.001, 0.01, 0.1, 1.0]  # untouched


def test_mine_file_without_size_classes_gets_the_schema_defaults(tmp_path):
    root = repo_copy(tmp_path)
    name = mine_file(root, "nogrid.yaml", drop=("size_classes",))
    done = snakemake(root, "results/shallow_weak/psd/primary.csv", "results/shallow_weak/config_used.yaml",
                     "--cores", "1", configfiles=(name,))  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    grid, _ = read_psd_csv(root / "results" / "shallow_weak" / "psd" / "primary.csv")
    assert grid.upper_m[0] == 4.0  # the schema default, not the example mine's 5.0
    used = yaml.safe_load((root / "results" / "shallow_weak" / "config_used.yaml").read_text())
    assert used == load_config(root / name)


def test_mine_file_without_a_name_is_refused_not_run_as_the_example(tmp_path):
    root = repo_copy(tmp_path)
    data = yaml.safe_load((REPO / "config" / "mines" / "shallow_weak.yaml").read_text())
    del data["mine"]["name"]
    name = write_overlay(root, "noname.yaml", data)
    done = snakemake(root, "-n", configfiles=(name,))
    assert done.returncode != 0
    assert "config key 'mine': 'name' is a required property" in done.stdout + done.stderr
    assert not (root / "results").exists()


def test_table_psd_mine_runs_like_load_config_accepts_it(tmp_path):
    root = repo_copy(tmp_path)
    table = {"model": "table", "size_m": [2.0, 1.0, 0.5, 0.25, 0.1], "retained": [0.1, 0.3, 0.3, 0.2, 0.1]}
    name = mine_file(root, "table.yaml", drop=("uncertainty",), primary_psd=table)  # its x50 and n
    cfg = load_config(root / name)  # accepted from Python …
    done = snakemake(root, "results/shallow_weak/summary.json", "results/shallow_weak/config_used.yaml",
                     "--cores", "1", configfiles=(name,))  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]  # … and by the workflow
    used = yaml.safe_load((root / "results" / "shallow_weak" / "config_used.yaml").read_text())
    assert used == cfg and "x50_m" not in used["primary_psd"]


def test_other_mine_gives_a_different_result(ci_results, tmp_path):
    """The quick-look nominal cave of another mine (its own DEM sector runs in `make run`)."""
    results, _ = ci_results
    root = repo_copy(tmp_path)
    quick = write_overlay(
        root, "quick.yaml", {"base": "config/mines/shallow_weak.yaml", "cave": {"loading": "nominal"}}
    )
    done = snakemake(root, "results/shallow_weak/summary.json", "--cores", "2", configfiles=(quick,))
    assert done.returncode == 0, done.stderr[-3000:]
    ours = json.loads((root / "results" / "shallow_weak" / "summary.json").read_text())
    ci = json.loads((results / "summary.json").read_text())
    assert ours["cave_loading"] == "nominal" and not (root / "results" / "cave").exists()
    assert ours["primary"]["p80_m"] < ci["primary"]["p80_m"]  # finer primary


def test_results_path_of_another_mine_is_not_a_target(ci_root):
    done = snakemake(ci_root, "results/foo/summary.json", "-n")
    assert done.returncode != 0
    assert "No rule to produce results/foo/summary.json" in done.stdout + done.stderr
    assert not (ci_root / "results" / "foo").exists()


# -- reruns: only what an edit touches --------------------------------------------------------------


def test_finished_run_has_nothing_to_do(ci_root):
    assert planned_jobs(snakemake(ci_root, "-n")) == {}


def test_changing_the_xi_list_reruns_no_liggghts_rule(ci_root):
    extra = write_overlay(ci_root, "xi.yaml", {"shear_cell": {"study_xi": {"xi": [0.002, 0.02, 0.2, 1.0]}}})
    jobs = planned_jobs(snakemake(ci_root, "-n", configfiles=(CI, extra)))
    assert "attrition_fits" in jobs and "shear_charts" in jobs
    assert not DEM_RULES & set(jobs), jobs


def test_changing_an_ore_or_circuit_value_reruns_no_liggghts_rule(ci_root):
    ore = write_overlay(ci_root, "ore.yaml", {"ore": {"a_pct": 60.0}})
    jobs = planned_jobs(snakemake(ci_root, "-n", configfiles=(CI, ore)))
    assert {"cave_hybrid", "circuit", "cave_to_mill"} <= set(jobs) and not DEM_RULES & set(jobs), jobs
    devices = load_config(REPO / BASE)["circuit"]["devices"]
    devices[2]["t10_pct"] = 9.0  # the gyratory
    circuit = write_overlay(ci_root, "circuit.yaml", {"circuit": {"devices": devices}})
    jobs = planned_jobs(snakemake(ci_root, "-n", configfiles=(CI, circuit)))
    assert "circuit" in jobs and "cave_hybrid" not in jobs and not DEM_RULES & set(jobs), jobs


def test_uncertainty_bands_bracket_the_forecasts_and_match_the_workflow(ci_results):
    results, cfg = ci_results
    bands = pd.read_csv(results / "uncertainty" / "bands.csv")
    assert np.all(bands["passing_p5"] <= bands["passing_p50"] + 1e-12)
    assert np.all(bands["passing_p50"] <= bands["passing_p95"] + 1e-12)
    inputs = cfg["uncertainty"]["inputs"]
    for window in windows(cfg):
        for stage in stage_names(cfg):
            rows = bands[(bands["window"] == window) & (bands["stage"] == stage)]
            grid, retained = read_psd_csv(results / "psd" / f"{stage}_{window}.csv")
            np.testing.assert_allclose(rows["size_m"], grid.upper_m, rtol=1e-12)
            # the sampled model at the config's values is the workflow's curve, to the bins' error
            assert np.abs(rows["passing_at_config"] - psd.passing(retained)).max() < 5e-3, (window, stage)
            assert (rows["passing_p95"] - rows["passing_p5"]).max() > 1e-3, (window, stage)  # a real band
    summary = json.loads((results / "uncertainty" / "summary.json").read_text())
    assert summary["model_runs"] == cfg["uncertainty"]["samples"] * (len(inputs) + 2)
    assert summary["band_samples"] == 2 * cfg["uncertainty"]["samples"]
    sensitivity = pd.read_csv(results / "uncertainty" / "sensitivity.csv")
    assert len(sensitivity) == 3 * len(inputs) and set(sensitivity["input"]) == set(inputs)
    assert np.all(np.isfinite(sensitivity[["S1", "ST", "S1_conf", "ST_conf"]].to_numpy()))


def test_an_uncertainty_edit_reruns_only_the_study_and_its_charts(ci_root):
    spec = {"uncertainty": {"inputs": {"ore.a_pct": {"distribution": "uniform", "low": 55.0, "high": 70.0}}}}
    jobs = set(
        planned_jobs(snakemake(ci_root, "-n", configfiles=(CI, write_overlay(ci_root, "unc.yaml", spec))))
    )
    assert {"uncertainty", "drawpoint_vs_time", "cave_to_mill"} <= jobs
    assert not (DEM_RULES | {"cave_hybrid", "circuit", "xi_backanalysis"}) & jobs, jobs


def test_config_override_on_the_command_line_merges_like_a_file(ci_root):
    done = snakemake(ci_root, "-n", "--config", "mine={name: other}")  # the rest of `mine` is kept
    jobs = planned_jobs(done)
    assert {"primary_psd", "cave_hybrid", "circuit", "config_used"} <= set(jobs), jobs
    assert not DEM_RULES & set(jobs)  # the mine's name is not a DEM key
    assert "results/other/summary.json" in done.stdout + done.stderr


def test_changing_mpi_ranks_reruns_the_dem_runs_it_keys(ci_root):
    """A run's last digits change with the rank count: a cached run is never reused for another."""
    ranks = write_overlay(ci_root, "ranks.yaml", {"shear_cell": {"ranks": 2}, "cave": {"dem": {"ranks": 2}}})
    assert DEM_RULES <= set(planned_jobs(snakemake(ci_root, "-n", configfiles=(CI, ranks))))


def test_changing_the_contact_stiffness_reruns_the_dem(ci_root):
    kn = write_overlay(ci_root, "kn.yaml", {"shear_cell": {"kn_n_per_m": 2000.0}})
    jobs = planned_jobs(snakemake(ci_root, "-n", configfiles=(CI, kn)))
    n_sigma = len(set(load_config(REPO / BASE)["shear_cell"]["study_stress"]["sigma_n_pa"]) | {24800.0})
    assert jobs.get("shear_compact") == n_sigma and jobs.get("shear_run") == n_sigma, jobs
    assert "cave_hybrid" not in jobs and "circuit" not in jobs and not CAVE_DEM_RULES & set(jobs)


@pytest.mark.parametrize(
    ("overlay", "reruns", "keeps"),
    [
        ({"cave": {"shear_efficiency_xi": 0.1}}, {"cave_hybrid", "circuit", "drawpoint_vs_time"}, DEM_RULES),
        ({"cave": {"air_gap_m": 5.0}}, {"cave_hybrid", "xi_backanalysis"}, DEM_RULES),
        (  # the draw's frames are temporary: new zones need the draw again, not the settle
            {"cave": {"zones": {"shear_rate_per_month": 1.0}}},
            {"cave_draw", "cave_histories", "cave_hybrid", "cave_resolution"},
            {"cave_settle", "shear_run", "cave_imz"},
        ),
        (
            {"cave": {"draw": {"event_steps": 300}}},
            {"cave_draw", "cave_histories", "cave_imz"},
            {"cave_settle", "shear_run"},
        ),
        ({"cave": {"dem": {"friction": 0.5}}}, {"cave_settle", "cave_draw", "cave_imz"}, {"shear_run"}),
    ],
)
def test_a_cave_edit_reruns_only_what_it_touches(ci_root, overlay, reruns, keeps):
    extra = write_overlay(ci_root, "cave_edit.yaml", overlay)
    jobs = set(planned_jobs(snakemake(ci_root, "-n", configfiles=(CI, extra))))
    assert reruns <= jobs and not keeps & jobs, jobs


def test_a_job_capped_below_the_ranks_its_results_are_keyed_by_is_refused(tmp_path):
    """--cores 1 caps a 2-rank job at 1 thread: it stops naming the key instead of filing a 1-rank
    run under a 2-rank key (and with 2 cores the same job runs on 2 ranks)."""
    root = repo_copy(tmp_path)
    ranks = write_overlay(root, "ranks.yaml", {"shear_cell": {"ranks": 2}})
    cfg = load_config(root / CI, root / ranks)
    target = (
        Path("results/shear_cell") / f"dem_{config_hash(dem_params(cfg))}" / "sigma_24800Pa" / "compact.json"
    )
    refused = snakemake(root, str(target), "--cores", "1", configfiles=(CI, ranks))
    assert refused.returncode != 0
    assert (
        "config key 'shear_cell.ranks' = 2, but this job got 1 MPI rank(s)" in refused.stdout + refused.stderr
    )
    done = snakemake(root, str(target), "--cores", "2", configfiles=(CI, ranks))
    assert done.returncode == 0, done.stderr[-3000:]
    assert " on 2 procs " in (root / target.parent / "compact.liggghts.log").read_text()


# -- shareable outputs and clear errors --------------------------------------------------------------


def test_outputs_name_no_machine_paths(ci_root):
    for path in (ci_root / "results").rglob("*"):
        if path.suffix in {".json", ".yaml", ".csv"}:
            text = path.read_text()
            assert str(ci_root) not in text and str(REPO) not in text and '"/' not in text, path
    lab = json.loads((ci_root / "results" / "ci" / "shear_cell" / "xi_b.json").read_text())["lab"]["csv"]
    shipped = REPO / "cavefrag" / "data" / "bridgwater_extrudate_c_reconstructed.csv"
    assert lab["path"] == "package:cavefrag/data/bridgwater_extrudate_c_reconstructed.csv"
    assert lab["sha256"] == __import__("hashlib").sha256(shipped.read_bytes()).hexdigest()


def test_bad_config_fails_before_any_job_with_one_line(tmp_path):
    root = repo_copy(tmp_path)
    bad = write_overlay(root, "bad.yaml", {"ore": {"a_pct": 162.0}})
    done = snakemake(root, "--cores", "1", configfiles=(CI, bad))
    assert done.returncode != 0
    output = done.stdout + done.stderr
    assert "config key 'ore.a_pct' = 162.0: 162.0 is greater than the maximum of 100" in output
    assert "Failed validating" not in output  # no raw JSON-Schema dump
    assert not (root / "results").exists()


def test_snakemake_lint_is_clean(ci_root):
    done = snakemake(ci_root, "--lint")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Lints for" not in done.stdout + done.stderr


def test_shear_cell_branch_invariants(ci_root):
    shear = ci_root / "results" / "ci" / "shear_cell"
    curves = pd.read_csv(shear / "attrition_curves.csv")
    for _, group in curves.groupby(["study", "xi", "sigma_n_pa"]):
        assert np.all((group.mean_m > 0.0) & (group.mean_m <= 1.0))
        assert np.all(np.diff(group.mean_m.to_numpy()) <= 0.0)  # attrition never undoes itself
    fits = pd.read_csv(shear / "attrition_fits.csv")
    study = fits[fits.study == "xi"].sort_values("xi")
    small = study[study.xi <= 0.1]
    assert np.allclose(small.rate / small.xi, small.omega_hat.iloc[0], rtol=0.03)  # rate ∝ ξ
    stress = fits[fits.study == "stress"].sort_values("sigma_n_pa")
    assert np.all(np.diff(stress.omega_hat.to_numpy()) > 0.0)  # more slip work at higher σ_N
    summary = json.loads((shear / "xi_b.json").read_text())
    assert summary["study_xi"]["xi_b"] == pytest.approx(
        summary["lab"]["alpha_b_per_strain"] / summary["study_xi"]["omega_hat"], rel=1e-12
    )
    for path in (shear / "attrition_vs_strain.png", shear / "stress_study.png"):
        assert matplotlib.image.imread(path)[..., :3].std() > 0.05


def test_xi_from_the_shear_cell_reaches_the_cave(ci_root):
    """`cave.shear_efficiency_xi: from_shear_cell` makes the shear cell's ξ_B an input of the cave."""
    spec = {"base": CI, "mine": {"name": "ci_xi_b"}, "cave": {"shear_efficiency_xi": "from_shear_cell"}}
    name = write_overlay(ci_root, "xi_from_cell.yaml", spec)
    target = "results/ci_xi_b/cave_energies.json"
    done = snakemake(ci_root, target, "--cores", "2", configfiles=(name,))
    jobs = re.findall(r"^(?:local)?rule (\w+):", done.stdout + done.stderr, re.M)
    assert done.returncode == 0 and "attrition_fits" in jobs and not DEM_RULES & set(jobs), done.stderr[
        -2000:
    ]
    energies = json.loads((ci_root / target).read_text())
    xi_b = json.loads((ci_root / "results" / "ci_xi_b" / "shear_cell" / "xi_b.json").read_text())
    assert energies["xi"]["source"] == "shear cell breakage_calibration xi_b"
    assert energies["xi"]["xi"] == xi_b["breakage_calibration"]["xi_b"] != xi_b["study_xi"]["xi_b"]
    assert energies["xi"]["lab_material"] == xi_b["breakage_calibration"]["lab_material"]


def test_xi_from_the_shear_cell_feeds_the_uncertainty_study(ci_root):
    """ξ ~ normal(ξ_B, its standard error) makes xi_b.json an input of the study, no DEM re-runs."""
    spec = {
        "base": CI,
        "mine": {"name": "ci_xi_u"},
        "uncertainty": {"inputs": {"cave.shear_efficiency_xi": {"distribution": "from_shear_cell"}}},
    }
    name = write_overlay(ci_root, "xi_from_cell_u.yaml", spec)
    target = "results/ci_xi_u/uncertainty/summary.json"
    done = snakemake(ci_root, target, "--cores", "2", configfiles=(name,))
    jobs = set(re.findall(r"^(?:local)?rule (\w+):", done.stdout + done.stderr, re.M))
    assert done.returncode == 0 and {"attrition_fits", "uncertainty"} <= jobs, done.stderr[-2000:]
    assert not DEM_RULES & jobs and "xi_backanalysis" not in jobs, jobs
    summary = json.loads((ci_root / target).read_text())
    xi_b = json.loads((ci_root / "results" / "ci_xi_u" / "shear_cell" / "xi_b.json").read_text())
    cave_xi = xi_b["breakage_calibration"]  # the cave's ξ_B, not law 3's (study_xi)
    (xi,) = [item for item in summary["inputs"] if item["key"] == "cave.shear_efficiency_xi"]
    assert xi["distribution"] == f"normal(mean {cave_xi['xi_b']:g}, sd {cave_xi['xi_b_se']:g})"


def test_a_run_interrupted_during_the_cave_draw_resumes_to_identical_outputs(ci_root, tmp_path):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) while LIGGGHTS draws the
    sector, then the same command again: it finishes, and every PSD and element table is byte for
    byte the one of the uninterrupted run. (The cave stage only: what follows it is a pure function
    of its tables, checked for determinism by every other workflow test.)"""
    import filecmp
    import os
    import signal
    import time

    root = repo_copy(tmp_path / "repo")
    target = "results/ci/cave/drawn_elements.csv"
    command = [*SNAKEMAKE, target, "--cores", "2", "--configfile", CI]
    process = subprocess.Popen(command, cwd=root, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 600
    while not any(
        "cave draw: " in p.read_text() for p in (root / "logs" / "cave").glob("settle_*/draw_*.log")
    ):
        assert process.poll() is None and time.monotonic() < deadline, "the draw never started"
        time.sleep(0.2)
    os.killpg(process.pid, signal.SIGINT)
    interrupted, _ = process.communicate(timeout=300)
    assert process.returncode != 0, interrupted[-2000:]
    assert not list((root / "results" / "cave").glob("settle_*/draw_*/draw.json")), "a cut draw was kept"
    resumed = snakemake(root, target, "--cores", "2")
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    compared = [
        path.relative_to(root)
        for pattern in ("results/ci/cave/*.csv", "results/cave/settle_*/draw_*/histories_*/*.csv")
        for path in sorted(root.glob(pattern))
    ]
    assert {p.name for p in compared} >= {"drawn_elements.csv", "drawpoint_psds.csv", "draw_log.csv"}
    different = [str(rel) for rel in compared if not filecmp.cmp(ci_root / rel, root / rel, shallow=False)]
    assert not different
