"""Overlays: a `base:` key names the file an overlay sits on; several files merge in order."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from cavefrag.config import ConfigError, load_config

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config"


def test_ci_overlay_alone_equals_base_then_overlay_without_its_base_key(tmp_path):
    overlay = yaml.safe_load((CONFIG / "ci.yaml").read_text())
    assert overlay.pop("base") == "config.yaml"
    plain = tmp_path / "ci_plain.yaml"
    plain.write_text(yaml.safe_dump(overlay))
    alone = load_config(CONFIG / "ci.yaml")
    assert alone == load_config(CONFIG / "config.yaml", plain)
    assert "base" not in alone
    base = load_config(CONFIG / "config.yaml")
    assert alone["ore"] == base["ore"] and alone["circuit"] == base["circuit"]  # inherited whole
    assert alone["size_classes"] == {**base["size_classes"], "bottom_m": 1.0e-3, "ratio": 2.0}  # key by key


def test_bases_chain_and_resolve_relative_to_the_overlay(tmp_path):
    (tmp_path / "sub").mkdir()
    first = tmp_path / "sub" / "first.yaml"
    first.write_text(f"base: {CONFIG / 'config.yaml'}\nmine:\n  name: first\n")
    second = tmp_path / "second.yaml"
    second.write_text("base: sub/first.yaml\ncave:\n  air_gap_m: 5.0\n")
    cfg = load_config(second)
    assert cfg["mine"]["name"] == "first" and cfg["cave"]["air_gap_m"] == 5.0
    assert (
        cfg["mine"]["rock_density_kg_m3"] == load_config(CONFIG / "config.yaml")["mine"]["rock_density_kg_m3"]
    )


def test_missing_base_is_refused_naming_key_and_value(tmp_path):
    overlay = tmp_path / "o.yaml"
    overlay.write_text("base: nowhere.yaml\nmine:\n  name: x\n")
    with pytest.raises(ConfigError, match=r"config key 'base' = 'nowhere.yaml' in .*o.yaml: no such file"):
        load_config(overlay)


def test_a_loop_of_bases_is_refused(tmp_path):
    (tmp_path / "a.yaml").write_text("base: b.yaml\n")
    (tmp_path / "b.yaml").write_text("base: a.yaml\n")
    with pytest.raises(
        ConfigError, match=r"config key 'base' = 'a.yaml' in .*b.yaml: the chain of bases loops back"
    ):
        load_config(tmp_path / "a.yaml")


@pytest.mark.parametrize("value", ["1.5", "[config.yaml]", "''"])
def test_base_must_be_a_file_path(tmp_path, value):
    overlay = tmp_path / "o.yaml"
    overlay.write_text(f"base: {value}\n")
    with pytest.raises(ConfigError, match=r"config key 'base' = .*: must be the path of a config file"):
        load_config(overlay)


def test_files_merge_as_snakemake_merges_its_configfiles():
    """The merge rule is Snakemake's ``update_config`` (the library no longer imports Snakemake): the
    same result on 5 000 random nested configs, empty sections and non-mapping values included."""
    import random

    from snakemake.utils import update_config

    from cavefrag.config.files import _update_nested

    rng = random.Random(7)

    def tree(depth: int = 0):
        if depth > 3 or rng.random() < 0.3:
            return rng.choice([1, 2.5, "a", [1, 2], None, {}])
        return {rng.choice("abcd"): tree(depth + 1) for _ in range(rng.randint(0, 3))}

    compared = 0
    for _ in range(5000):
        merged, overlay = tree(), tree()
        if isinstance(merged, dict) and isinstance(overlay, dict):
            ours, theirs = copy.deepcopy(merged), copy.deepcopy(merged)
            _update_nested(ours, overlay)
            update_config(theirs, overlay)
            assert ours == theirs, (merged, overlay)
            compared += 1
    assert compared > 1000


@pytest.mark.parametrize(
    "name", ["config.yaml", "ci.yaml", "mines/shallow_weak.yaml", "mines/deep_strong.yaml"]
)
def test_defaults_are_filled_as_snakemake_fills_them(name):
    """``fill_schema_defaults`` gives what ``snakemake.utils.validate(..., set_default=True)`` gives."""
    from snakemake.utils import validate

    from cavefrag.config.defaults import fill_schema_defaults
    from cavefrag.config.files import merge_config_files
    from cavefrag.core.resources import SCHEMA_PATH
    from cavefrag.core.schema import load_schema

    raw = merge_config_files([REPO / "config" / name])
    ours, theirs = copy.deepcopy(raw), copy.deepcopy(raw)
    fill_schema_defaults(ours, load_schema())
    validate(theirs, str(SCHEMA_PATH), set_default=True)
    assert ours == theirs and ours != raw
    assert yaml.safe_dump(ours, sort_keys=False) == yaml.safe_dump(theirs, sort_keys=False)  # key order too
