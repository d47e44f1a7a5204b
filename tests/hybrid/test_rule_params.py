"""The hybrid rules' params hold exactly what each path reads: editing a key one path does not read
changes nothing of its params (so Snakemake re-runs nothing)."""

from __future__ import annotations

import copy

from cavefrag.config import load_config
from cavefrag.hybrid.products import nominal_loading
from cavefrag.hybrid.rule_params import hybrid_config, hybrid_params

DEFAULT = "config/config.yaml"


def test_the_dem_path_does_not_read_the_nominal_loading() -> None:
    cfg = load_config(DEFAULT)
    edited = copy.deepcopy(cfg)
    edited["cave"]["nominal"]["shear_strain"] *= 2.0
    assert hybrid_params(edited, dem=True) == hybrid_params(cfg, dem=True)
    assert hybrid_params(edited, dem=False) != hybrid_params(cfg, dem=False)


def test_the_nominal_path_does_not_read_the_energy_bins() -> None:
    cfg = load_config(DEFAULT)
    edited = copy.deepcopy(cfg)
    edited["cave"]["energy_bins"] = None if cfg["cave"]["energy_bins"] else 16
    assert hybrid_params(edited, dem=False) == hybrid_params(cfg, dem=False)
    assert hybrid_params(edited, dem=True) != hybrid_params(cfg, dem=True)


def test_a_script_rebuilds_the_sections_it_reads_and_the_nominal_loading_from_them() -> None:
    cfg = load_config(DEFAULT)
    params = hybrid_params(cfg, dem=False)
    rebuilt = hybrid_config(params["mine"], params["ore"], params["cave"])
    assert rebuilt["ore"] == cfg["ore"]
    loading = nominal_loading(rebuilt["cave"])
    assert loading.shear_strain[0] == cfg["cave"]["nominal"]["shear_strain"]
    assert loading.fall_height_m[0] == cfg["cave"]["air_gap_m"]
