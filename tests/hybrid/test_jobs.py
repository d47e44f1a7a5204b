"""The hybrid stages' workflow jobs on a fake DEM draw: every output a rule names is written, the
tables agree with each other (drawpoints blend to the window PSD, batches to the window mass), ξ
comes from where the config says, and the nominal quick look is the same in every window."""

from __future__ import annotations

import json
import logging

import numpy as np
import pandas as pd
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.energy import impact_specific_energy
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.jobs import cave_hybrid, cave_nominal
from cavefrag.hybrid.precision import BATCHES
from cavefrag.hybrid.rule_params import hybrid_config, hybrid_params
from cavefrag.hybrid.windows import reporting_windows
from tests.hybrid.sectors import default_config, write_fake_draw, write_primary

LOG = logging.getLogger("cavefrag.tests")


def outputs_of(folder, labels, *tables):
    """The named outputs of a hybrid rule under ``folder`` (paths.smk's ``hybrid_outputs`` and ``tables``)."""
    names = {f"{stage}_{w}": folder / f"{stage}_{w}.csv" for stage in CAVE_STAGES for w in labels}
    names |= {f"xi1_{w}": folder / f"xi1_{w}.csv" for w in labels}
    return names | {name: folder / f"{name}.out" for name in tables}


def run_hybrid(tmp_path, xi_b=None, **cave):
    cfg = default_config(**cave)
    labels = [w.label for w in reporting_windows(cfg["mine"]["report_months"])]
    histories, draw_log = write_fake_draw(tmp_path)
    primary = write_primary(cfg, tmp_path / "primary.csv")
    outputs = outputs_of(tmp_path / "out", labels, "drawpoints", "batches", "elements", "energies")
    summary = cave_hybrid(
        hybrid_config(**hybrid_params(cfg, dem=True)), primary, histories, draw_log, xi_b, outputs, LOG
    )
    return cfg, labels, outputs, summary


def test_cave_hybrid_writes_every_output_and_the_drawpoints_blend_to_the_window(tmp_path):
    _, labels, outputs, summary = run_hybrid(tmp_path)
    assert summary == json.loads(outputs["energies"].read_text())
    assert summary["windows"] == labels and summary["xi"]["source"] == "config cave.shear_efficiency_xi"
    drawpoints = pd.read_csv(outputs["drawpoints"])
    for k, label in enumerate(labels):
        grid, window_psd = read_psd_csv(outputs[f"drawpoint_{label}"])
        rows = drawpoints[drawpoints.window == label]
        assert rows.drawpoint.nunique() == 2 and len(rows) == 2 * grid.n
        mass = rows.groupby("drawpoint", sort=True)["mass_kg"].first()
        assert mass.sum() == pytest.approx(summary["window_mass_kg"][k], rel=1e-12)
        blended = (
            sum(m * rows[rows.drawpoint == dp].retained.to_numpy() for dp, m in mass.items()) / mass.sum()
        )
        assert blended == pytest.approx(window_psd, abs=1e-12)
        for stage in CAVE_STAGES:
            assert read_psd_csv(outputs[f"{stage}_{label}"])[1].sum() == pytest.approx(1.0, abs=1e-9)
        # ξ = 1 shears harder than the config's ξ: the contrast is finer
        xi1 = read_psd_csv(outputs[f"xi1_{label}"])[1]
        assert psd.size_at_passing(grid, xi1, 0.8) < psd.size_at_passing(grid, window_psd, 0.8)


def test_cave_hybrid_batches_cut_each_window_and_the_elements_carry_their_energies(tmp_path):
    _, labels, outputs, summary = run_hybrid(tmp_path)
    batches = pd.read_csv(outputs["batches"])
    assert list(batches.window.unique()) == labels
    for k, label in enumerate(labels):
        rows = batches[(batches.window == label) & (batches.stage == "drawpoint")]
        assert rows.batch.nunique() == BATCHES
        batch_mass = rows.groupby("batch")["mass_kg"].first().sum()
        assert batch_mass == pytest.approx(summary["window_mass_kg"][k], rel=1e-12)
    elements = pd.read_csv(outputs["elements"])
    assert sum(w["elements"] for w in summary["per_window"].values()) == len(elements)
    expected = impact_specific_energy(elements["fall_height_m"].to_numpy())
    assert elements["impact_energy_j_per_kg"].to_numpy() == pytest.approx(expected, rel=1e-15)
    assert summary["mass_check"]["relative_difference_log_vs_elements"] == pytest.approx(0.0, abs=1e-12)
    assert summary["warm_up"]["elements_drawn"] > 0  # the fake draw's first DEM month is the warm-up


def test_cave_hybrid_takes_xi_from_the_shear_cell_when_the_config_says_so(tmp_path):
    xi_b = tmp_path / "xi_b.json"
    calibration = {
        "flag": "ok",
        "xi_b": 0.2,
        "xi_b_se": 0.01,
        "lab_material": {"a_pct": 62.0},
        "sigma_n_pa": 1e5,
    }
    xi_b.write_text(json.dumps({"breakage_calibration": calibration}))
    _, _, _, summary = run_hybrid(tmp_path, xi_b=xi_b, shear_efficiency_xi="from_shear_cell")
    assert summary["xi"]["source"] == "shear cell breakage_calibration xi_b"
    assert summary["xi"]["xi"] == 0.2 and summary["xi"]["sigma_n_pa"] == 1e5
    with pytest.raises(ValueError, match=r"needs the shear-cell xi_b\.json"):
        run_hybrid(tmp_path / "none", shear_efficiency_xi="from_shear_cell")


def test_cave_nominal_is_one_path_in_every_window(tmp_path, caplog):
    cfg = default_config(loading="nominal")
    labels = [w.label for w in reporting_windows(cfg["mine"]["report_months"])]
    outputs = outputs_of(tmp_path / "out", labels, "energies")
    primary = write_primary(cfg, tmp_path / "primary.csv")
    with caplog.at_level(logging.WARNING, logger=LOG.name):
        summary = cave_nominal(hybrid_config(**hybrid_params(cfg, dem=False)), primary, labels, outputs, LOG)
    assert "cave.loading = nominal" in caplog.text
    assert summary == json.loads(outputs["energies"].read_text())
    assert summary["impact_specific_energy_j_per_kg"] == pytest.approx(
        float(impact_specific_energy(cfg["cave"]["air_gap_m"]))
    )
    for stage in ("drawpoint", "cave_shear", "xi1"):
        first, *others = (read_psd_csv(outputs[f"{stage}_{w}"])[1] for w in labels)
        assert others and all(np.array_equal(first, other) for other in others)
    _, primary_psd = read_psd_csv(primary)
    _, drawpoint = read_psd_csv(outputs[f"drawpoint_{labels[0]}"])
    grid = psd.grid_from_config(cfg["size_classes"])
    assert psd.size_at_passing(grid, drawpoint, 0.8) < psd.size_at_passing(grid, primary_psd, 0.8)
