"""`snakemake speed_accuracy --configfile config/ci.yaml` for real, from the root of a repository copy:
every setting a cached job, tables whose errors are measured against the knob's reference run."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cavefrag.config import load_config
from cavefrag.studies.settings import study_settings
from cavefrag.studies.speed_accuracy import COST_TIE
from tests.workflow_runs import CI, planned_jobs, repo_copy, snakemake, write_overlay

pytestmark = pytest.mark.workflow
DEM_STUDY_RULES = {"study_shear_compact", "study_shear_run", "study_cave_settle", "study_cave_draw"}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = repo_copy(tmp_path_factory.mktemp("speed_accuracy"))
    done = snakemake(root, "speed_accuracy", "--cores", "2")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    out = root / "results" / "ci" / "speed_accuracy"
    tables = {
        name: pd.read_csv(out / f"{name}.csv") for name in ("shear_cell", "cave", "comminution", "defaults")
    }
    return root, tables


def test_one_row_per_setting_and_each_reference_exact(study) -> None:
    root, tables = study
    cfg = load_config(root / CI)
    for name in ("shear_cell", "cave"):
        table = tables[name]
        settings = study_settings(cfg, name)
        assert table.knob.tolist() == [s.knob for s in settings]
        assert table.value.to_numpy() == pytest.approx([s.value for s in settings], rel=1e-12)
        budgeted = (
            ["omega_hat_error"] if name == "shear_cell" else ["p50_error", "p80_error", "passing_error_pp"]
        )
        assert np.abs(table.loc[table.is_reference, budgeted].to_numpy()).max() < 1e-10
        assert (table["wall_time_s"] > 0.0).all()


def test_the_default_is_one_run_shared_by_every_knob(study) -> None:
    """Defaults of every knob are the same DEM run: identical figures (and different ones elsewhere)."""
    _, tables = study
    shear = tables["shear_cell"]
    defaults = shear[shear.is_default]
    assert defaults["omega_hat"].nunique() == 1 and defaults["wall_time_s"].nunique() == 1
    assert shear.loc[~shear.is_default, "omega_hat"].nunique() == (~shear.is_default).sum()
    cave = tables["cave"]
    figures = [c for c in cave.columns if c.startswith("p50_m_")]
    assert len(figures) == 2  # two windows
    assert (cave.loc[cave.is_default, figures].nunique() == 1).all()


def test_sampling_changes_omega_hat_little_and_each_particle_more(study) -> None:
    """Sampling every 25 instead of 50 steps samples the same trajectories: the ensemble ω̂ moves by
    far less than the budget, while single particles' slip work differs by a measurable amount."""
    _, tables = study
    shear = tables["shear_cell"].set_index("knob")
    row = shear.loc["sample_every_steps"].set_index("value").loc[50.0]
    assert row["omega_hat_error"] < 0.2 * 0.02
    assert 1e-3 < row["per_particle_slip_error"] < 0.2
    assert np.isnan(
        shear.loc["particles", "per_particle_slip_error"]
    ).all()  # other knobs change the dynamics


def test_coarser_settings_have_errors_and_the_defaults_table_says_which_is_cheapest(study) -> None:
    _, tables = study
    cave = tables["cave"]
    coarse = cave[~cave.is_reference]
    assert (coarse[["p50_error", "p80_error", "passing_error_pp"]].max(axis=1) > 0.0).all()
    defaults = tables["defaults"]
    assert len(defaults) == 12  # 5 shear-cell, 5 cave, 2 comminution knobs
    for _, row in defaults.iterrows():
        table = tables[row.study]
        rows = table[table.knob == row.knob]
        ok = rows[rows.budget_ratio <= 1.0]
        default = ok[ok.is_default]
        if len(default) and default.wall_time_s.iloc[0] <= (1.0 + COST_TIE) * ok.wall_time_s.min():
            assert row.cheapest_within_budget == row.default  # not worth a change
        else:
            assert row.cheapest_wall_time_s == pytest.approx(ok.wall_time_s.min())


def test_comminution_on_the_ci_histories(study) -> None:
    """One product per element is the bins' reference and the default; more bins come closer to it;
    the coarser 2√2 sieve ratio misses the CI grid's ratio-2 reference."""
    _, tables = study
    table = tables["comminution"].set_index(["knob", "value"])
    assert table.loc[("energy_bins", 0.0), "is_reference"] and table.loc[("energy_bins", 0.0), "is_default"]
    bins = table.loc["energy_bins"].drop(index=0.0)
    assert (bins["passing_error_pp"] > 0.0).all()
    assert bins.loc[64.0, "passing_error_pp"] < bins.loc[8.0, "passing_error_pp"]
    assert table.loc[("size_ratio", 2.0), "is_reference"]
    assert (
        table.loc[("size_ratio", 2.8284271247461903), "passing_error_pp"] > bins.loc[8.0, "passing_error_pp"]
    )


def test_rerun_is_cached_and_a_budget_change_reruns_no_dem(study) -> None:
    root, _ = study
    assert planned_jobs(snakemake(root, "speed_accuracy", "-n")) == {}
    overlay = write_overlay(
        root, "budget.yaml", {"base": CI, "speed_accuracy": {"budget": {"omega_hat": 0.05}}}
    )
    jobs = planned_jobs(snakemake(root, "speed_accuracy", "-n", configfiles=(overlay,)))
    assert jobs and not (set(jobs) & (DEM_STUDY_RULES | {"study_cave_histories"})), jobs
