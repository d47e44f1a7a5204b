"""Study settings: one knob changed at a time, the default once per knob, the finest value the
reference, every setting checked before anything runs."""

from __future__ import annotations

import copy

import pytest

from cavefrag.config import ConfigError, load_config, validate_config
from cavefrag.core.hashing import config_hash
from cavefrag.shear_cell.setup import dem_params
from cavefrag.studies.settings import KNOBS, STUDIES, apply_setting, study_base, study_settings


@pytest.fixture(scope="module")
def cfg() -> dict:
    return load_config("config/config.yaml")


def flatten(tree: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        out |= flatten(value, name + ".") if isinstance(value, dict) else {name: value}
    return out


@pytest.mark.parametrize("study", STUDIES)
def test_each_setting_changes_only_its_knob(cfg: dict, study: str) -> None:
    base = flatten(study_base(cfg, study))
    for setting in study_settings(cfg, study):
        changed = {k for k, v in flatten(setting.config).items() if base[k] != v}
        allowed = {KNOBS[study][setting.knob].key}
        if setting.knob == "particles":
            allowed |= {"shear_cell.length_x_m", "shear_cell.length_y_m"}
        assert changed <= allowed, (setting.label, changed)
        assert bool(changed) != setting.is_default or setting.knob == "energy_bins", setting.label


@pytest.mark.parametrize("study", STUDIES)
def test_one_default_and_one_finest_reference_per_knob(cfg: dict, study: str) -> None:
    settings = study_settings(cfg, study)
    for knob, spec in KNOBS[study].items():
        rows = [s for s in settings if s.knob == knob]
        assert sum(s.is_default for s in rows) == 1 and sum(s.is_reference for s in rows) == 1
        values = [s.value for s in rows]
        ref = next(s.value for s in rows if s.is_reference)
        if knob == "energy_bins":
            assert ref == 0.0  # one product per element is exact
        else:
            assert ref == (max(values) if spec.finer == "larger" else min(values))


def test_the_shear_default_is_the_main_workflows_run(cfg: dict) -> None:
    """Same DEM values, same hash: the default setting is the mine's own shear-cell run."""
    default = next(s for s in study_settings(cfg, "shear_cell") if s.is_default)
    assert config_hash(dem_params(default.config)) == config_hash(dem_params(cfg))


def test_particle_count_keeps_the_layer_height(cfg: dict) -> None:
    """Particles per plan area stay the mine's, so the cell keeps its height when the count changes."""
    density = cfg["shear_cell"]["particles"] / (
        cfg["shear_cell"]["length_x_m"] * cfg["shear_cell"]["length_y_m"]
    )
    for n in (500, 3000):
        shear = apply_setting(cfg, "shear_cell", "particles", n)["shear_cell"]
        assert shear["particles"] == n
        assert n / (shear["length_x_m"] * shear["length_y_m"]) == pytest.approx(density, rel=1e-12)


def test_the_cave_study_runs_on_its_own_sector(cfg: dict) -> None:
    sector = cfg["speed_accuracy"]["cave"]["sector"]
    for setting in study_settings(cfg, "cave"):
        for key, value in sector.items():
            if setting.knob != key:
                assert setting.config["cave"]["sector"][key] == value
        assert setting.config["mine"]["report_months"] == cfg["speed_accuracy"]["cave"]["report_months"]


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (
            ("cave", "element_radius_m"),
            [2.0],
            "speed_accuracy.cave.element_radius_m' = 2: .*no drawbell slope",
        ),
        (
            ("shear_cell", "timestep_fraction"),
            [0.5],
            "speed_accuracy.shear_cell.timestep_fraction' = 0.5: .*Rayleigh",
        ),
        (
            ("comminution", "size_ratio"),
            [1.01],
            "speed_accuracy.comminution.size_ratio' = 1.01: .*size classes",
        ),
        (
            ("cave", "sector"),
            {"column_height_m": "high"},
            "speed_accuracy.cave.sector': 'high' is not of type",
        ),
        (("cave", "event_steps"), [float("nan")], "speed_accuracy.cave.event_steps"),
    ],
)
def test_a_setting_that_cannot_run_is_refused_at_validation(cfg: dict, path, value, message) -> None:
    bad = copy.deepcopy(cfg)
    bad["speed_accuracy"][path[0]][path[1]] = value
    with pytest.raises(ConfigError, match=message):
        validate_config(bad)


def test_unknown_study_is_refused(cfg: dict) -> None:
    with pytest.raises(ValueError, match="unknown study 'mill'"):
        study_settings(cfg, "mill")
