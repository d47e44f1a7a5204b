"""The uncertainty and back-analysis rules' params: what their sampled model reads, cave.nominal only
for a nominal cave, and the back-analysis only the priors it fits with ξ."""

from __future__ import annotations

import copy
from types import SimpleNamespace

from cavefrag.config import load_config
from cavefrag.hybrid.checks import fit_with_keys
from cavefrag.hybrid.products import nominal_loading
from cavefrag.studies.rule_params import backanalysis_params, model_params
from cavefrag.studies.uncertainty.study import model_config

DEFAULT = "config/config.yaml"


def test_a_dem_mines_model_does_not_read_the_nominal_loading() -> None:
    cfg = load_config(DEFAULT)
    assert cfg["cave"]["loading"] == "dem"
    edited = copy.deepcopy(cfg)
    edited["cave"]["nominal"]["normal_stress_pa"] *= 2.0
    assert model_params(edited) == model_params(cfg)


def test_a_nominal_mines_model_gets_the_nominal_loading_back_as_its_config() -> None:
    cfg = load_config(DEFAULT)
    cfg["cave"]["loading"] = "nominal"
    model = model_config(SimpleNamespace(**model_params(cfg)))
    assert model["cave"]["loading"] == "nominal"
    loading = nominal_loading(model["cave"])
    assert loading.normal_stress_pa[0] == cfg["cave"]["nominal"]["normal_stress_pa"]


def test_the_backanalysis_reads_only_the_priors_it_fits_with_xi() -> None:
    cfg = load_config(DEFAULT)
    fitted = fit_with_keys(cfg)
    others = [k for k in cfg["uncertainty"]["inputs"] if k not in fitted]
    assert fitted and others
    edited = copy.deepcopy(cfg)
    edited["uncertainty"]["inputs"][others[0]]["relative_sd"] = 0.33
    assert backanalysis_params(edited) == backanalysis_params(cfg)
    assert model_params(edited) != model_params(cfg)
    edited["uncertainty"]["inputs"][fitted[0]] = {"distribution": "lognormal", "log_sd": 0.9}
    assert backanalysis_params(edited) != backanalysis_params(cfg)
