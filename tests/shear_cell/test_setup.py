"""The shear-cell DEM keys (cavefrag.shear_cell.setup): an explicit whitelist that the DEM rules' params
and the hash both use."""

from __future__ import annotations

from pathlib import Path

import pytest

from cavefrag.config import load_config
from cavefrag.core.hashing import config_hash
from cavefrag.core.schema import load_schema
from cavefrag.shear_cell.setup import DEM_CONFIG_KEYS, ShearCellSetup, dem_params

REPO = Path(__file__).resolve().parents[2]
NOT_DEM = {"shear_cell": {"study_xi", "study_stress"}, "numerics": set()}
"""Keys of the DEM sections that the runs do not read: post-processing lists. (MPI ranks are keyed:
a run's last digits change with the decomposition.)"""


@pytest.fixture(scope="module")
def cfg() -> dict:
    return load_config(REPO / "config" / "ci.yaml")


@pytest.mark.parametrize("section", sorted(DEM_CONFIG_KEYS))
def test_every_schema_key_is_either_dem_or_declared_post_processing(section):
    keys = set(load_schema()["properties"][section]["properties"])
    assert set(DEM_CONFIG_KEYS[section]).isdisjoint(NOT_DEM[section])
    assert keys == set(DEM_CONFIG_KEYS[section]) | NOT_DEM[section]  # a new key needs a decision


def test_hash_changes_with_every_dem_key_and_no_other(cfg):
    reference = config_hash(dem_params(cfg))
    for section, keys in DEM_CONFIG_KEYS.items():
        for key in keys:
            edited = {**cfg, section: {**cfg[section], key: "edited"}}
            assert config_hash(dem_params(edited)) != reference, (section, key)
    for section, keys in NOT_DEM.items():
        for key in keys:
            edited = {**cfg, section: {**cfg[section], key: "edited"}}
            assert config_hash(dem_params(edited)) == reference, (section, key)
    edited = {**cfg, "ore": {**cfg["ore"], "a_pct": 1.0}}
    assert config_hash(dem_params(edited)) == reference


def test_the_setup_reads_only_whitelisted_keys(cfg):
    only = dem_params(cfg)
    assert ShearCellSetup.from_config(only) == ShearCellSetup.from_config({k: cfg[k] for k in only})
