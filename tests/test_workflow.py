"""Real Snakemake runs of the whole chain on the CI config and on a second mine."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cavefrag.comminution import psd
from cavefrag.config import load_config
from cavefrag.tables import read_psd_csv

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
pytestmark = pytest.mark.workflow


def run_snakemake(workdir: Path, configfile: Path, *extra: str) -> subprocess.CompletedProcess:
    command = [*SNAKEMAKE, "-s", str(REPO / "Snakefile"), "--directory", str(workdir)]
    command += ["--configfile", str(configfile), "--cores", "2", *extra]
    return subprocess.run(command, capture_output=True, text=True, check=False, timeout=600)


def stage_names(cfg: dict) -> list[str]:
    return [
        "primary",
        "cave_impact",
        "cave_shear",
        "drawpoint",
        *(d["name"] for d in cfg["circuit"]["devices"]),
    ]


@pytest.fixture(scope="module")
def ci_run(tmp_path_factory) -> tuple[Path, dict]:
    workdir = tmp_path_factory.mktemp("ci")
    done = run_snakemake(workdir, REPO / "config" / "ci.yaml")
    assert done.returncode == 0, done.stderr[-3000:]
    return workdir / "results" / "ci", load_config(REPO / "config" / "ci.yaml")


def test_every_stage_csv_is_a_normalised_psd_getting_finer(ci_run):
    results, cfg = ci_run
    previous = None
    for stage in stage_names(cfg):
        _, retained = read_psd_csv(results / "psd" / f"{stage}.csv")  # checks sum = 1, ≥ 0
        assert retained.sum() == pytest.approx(1.0, abs=1e-12)
        if previous is not None:  # every stage only breaks rock: passing never decreases
            assert np.all(psd.passing(retained) >= psd.passing(previous) - 1e-12), stage
        previous = retained
    _, sag = read_psd_csv(results / "psd" / "sag_feed.csv")
    assert np.array_equal(sag, previous)


def test_summary_matches_the_csvs(ci_run):
    results, cfg = ci_run
    summary = json.loads((results / "summary.json").read_text())
    assert list(summary) == [*stage_names(cfg), "sag_feed"]
    for stage in stage_names(cfg):
        grid, retained = read_psd_csv(results / "psd" / f"{stage}.csv")
        assert summary[stage]["p80_m"] == pytest.approx(psd.size_at_passing(grid, retained, 0.8), rel=1e-12)
        assert summary[stage]["p50_m"] < summary[stage]["p80_m"]
    assert summary["sag_feed"]["p80_m"] < summary["drawpoint"]["p80_m"] < summary["primary"]["p80_m"]
    assert summary["sag_feed"]["percent_below_1mm"] > summary["primary"]["percent_below_1mm"]


def test_chart_is_a_real_png(ci_run):
    results, _ = ci_run
    image = __import__("matplotlib.image").image.imread(results / "charts" / "cave_to_mill.png")
    assert image.shape[0] > 400 and image.shape[1] > 600
    assert image[..., :3].std() > 0.05  # not a blank canvas


def test_other_mine_gives_a_different_result(tmp_path, ci_run):
    results, _ = ci_run
    mine = REPO / "config" / "mines" / "shallow_weak.yaml"
    done = run_snakemake(tmp_path, mine, "results/shallow_weak/summary.json")  # comminution chain only
    assert done.returncode == 0, done.stderr[-3000:]
    ours = json.loads((tmp_path / "results" / "shallow_weak" / "summary.json").read_text())
    ci = json.loads((results / "summary.json").read_text())
    assert ours["drawpoint"]["p80_m"] < ci["drawpoint"]["p80_m"]  # finer primary, softer ore


def test_bad_config_fails_before_any_job(tmp_path):
    text = (REPO / "config" / "ci.yaml").read_text().replace("a_pct: 62.0", "a_pct: 162.0")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    done = run_snakemake(tmp_path, bad)
    assert done.returncode != 0
    assert "162.0 is greater than the maximum of 100" in done.stderr + done.stdout
    assert not (tmp_path / "results").exists()


def test_snakemake_lint_is_clean(tmp_path):
    shutil.copy(REPO / "config" / "ci.yaml", tmp_path / "ci.yaml")
    done = subprocess.run(
        [*SNAKEMAKE, "-s", str(REPO / "Snakefile"), "--configfile", str(tmp_path / "ci.yaml"), "--lint"],
        capture_output=True, text=True, check=False, cwd=REPO, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Lints for" not in done.stdout + done.stderr


def test_shear_cell_branch_invariants(ci_run):
    results, _ = ci_run
    shear = results.parent / "shear_cell"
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
        image = __import__("matplotlib.image").image.imread(path)
        assert image[..., :3].std() > 0.05
