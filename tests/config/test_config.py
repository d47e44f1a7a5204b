"""Config loading: defaults, the shipped mines, and clear errors for bad input before anything runs."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from cavefrag.config import ConfigError, load_config, validate_config
from cavefrag.configdoc import key_table

REPO = Path(__file__).resolve().parents[2]
SHIPPED = [
    (REPO / "config" / "config.yaml",),
    *((path,) for path in sorted((REPO / "config" / "mines").glob("*.yaml"))),
    (REPO / "config" / "ci.yaml",),  # an overlay with base: config.yaml
]


@pytest.fixture(scope="module")
def base() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


@pytest.mark.parametrize("paths", SHIPPED, ids=lambda paths: "+".join(p.name for p in paths))
def test_shipped_configs_are_valid(paths):
    cfg = load_config(*paths)
    assert cfg["size_classes"]["ratio"] > 1.0
    assert cfg["mine"]["bulk_porosity"] > 0.0


def test_at_least_two_distinct_example_mines():
    mines = [load_config(p) for p in (REPO / "config" / "mines").glob("*.yaml")]
    assert len(mines) >= 2
    assert len({m["mine"]["name"] for m in mines}) == len(mines)
    assert len({(m["ore"]["a_pct"] * m["ore"]["b_t_per_kwh"], m["cave"]["air_gap_m"]) for m in mines}) == len(
        mines
    )


def test_defaults_are_filled(base):
    cfg = copy.deepcopy(base)
    del cfg["size_classes"]
    cfg["mine"].pop("bulk_porosity", None)
    out = validate_config(cfg)
    assert out["size_classes"] == {"top_m": 4.0, "bottom_m": 1.0e-4, "ratio": pytest.approx(2**0.5)}
    assert out["mine"]["bulk_porosity"] == 0.35
    assert "size_classes" not in cfg  # the caller's dict is not modified


def _set(cfg: dict, dotted: str, value) -> None:
    *parents, last = dotted.split(".")
    node = cfg
    for key in parents:
        node = node[int(key)] if key.isdigit() else node[key]
    if value is _DELETE:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value


_DELETE = object()

BAD_INPUTS = [
    (
        "mine.rock_density_kg_m3",
        -2700.0,
        r"'mine.rock_density_kg_m3' = -2700.0: .*less than or equal to the minimum of 0",
    ),
    (
        "mine.rock_density_kg_m3",
        0.0,
        r"'mine.rock_density_kg_m3' = 0.0: .*less than or equal to the minimum of 0",
    ),
    (
        "mine.rock_density_kg_m3",
        "2700",
        r"'mine.rock_density_kg_m3' = '2700': '2700' is not of type 'number'",
    ),
    ("ore.a_pct", 120.0, r"'ore.a_pct' = 120.0: 120.0 is greater than the maximum of 100"),
    ("ore.b_t_per_kwh", 0.0, r"'ore.b_t_per_kwh' = 0.0: .*less than or equal to the minimum of 0"),
    ("ore.b_t_per_kwh", -1.0, r"'ore.b_t_per_kwh' = -1.0"),
    ("ore.t_family.t2", [35.0, 30.0, 76.0, 87.0, 94.0], r"'ore.t_family'.*t2 is not monotone"),
    ("ore.t_family.t4", [21.0, 38.0], r"'ore.t_family'.*t4 must have 5 values"),
    (
        "circuit.devices.2.k1_m",
        0.5,
        r"'circuit.devices'.*crusher 'gyratory': k1_m \(0.5\) must be smaller than k2_m \(0.35\)",
    ),
    (
        "circuit.devices.1.type",
        "hammer_mill",
        r"'circuit.devices\[1\].type' = 'hammer_mill': 'hammer_mill' is not one of",
    ),
    (
        "mine.colour",
        "red",
        r"'mine'.*Additional properties are not allowed \('colour' was unexpected\)",
    ),
    ("shear_efficiency", 0.05, r"<top level>.*\('shear_efficiency' was unexpected\)"),
    ("cave.air_gap_m", "twenty", r"'cave.air_gap_m' = 'twenty': 'twenty' is not of type 'number'"),
    ("cave.air_gap_m", -5.0, r"'cave.air_gap_m' = -5.0: -5.0 is less than the minimum of 0"),
    ("mine.name", "x; shell rm -rf /", r"'mine.name' = 'x; shell rm -rf /': .*does not match"),
    (
        "size_classes",
        {"top_m": 0.1, "bottom_m": 1.0e-4},
        r"'primary_psd.x50_m' = 0.6: must be below size_classes.top_m",
    ),
    ("circuit.devices.3.drop_height_m", -3.0, r"'circuit.devices\[3\].drop_height_m' = -3.0"),
    (
        "circuit.devices.0.bypass",
        1.0,
        r"'circuit.devices\[0\].bypass' = 1.0: 1.0 is greater than or equal to the maximum of 1",
    ),
    ("primary_psd.n", _DELETE, r"'primary_psd'.*'n' is a required property"),
    (
        "cave.shear_efficiency_xi",
        1.5,
        r"'cave.shear_efficiency_xi' = 1.5: 1.5 is greater than the maximum of 1",
    ),
    ("circuit.devices.4.count", 2.5, r"'circuit.devices\[4\].count'|'circuit.devices\[4\]'"),
    ("ore.hardin.fractal_dimension", 3.0, r"'ore.hardin.fractal_dimension' = 3.0"),
]


@pytest.mark.parametrize(
    ("key", "value", "message"),
    BAD_INPUTS,
    ids=[(f"{k} deleted" if v is _DELETE else f"{k}={v!r}")[:60] for k, v, _ in BAD_INPUTS],
)
def test_bad_input_is_rejected_with_key_and_value(base, key, value, message):
    cfg = copy.deepcopy(base)
    _set(cfg, key, value)
    with pytest.raises(ConfigError, match=message):
        validate_config(cfg)


def test_table_psd_must_sum_to_one(base):
    cfg = copy.deepcopy(base)
    cfg["primary_psd"] = {"model": "table", "size_m": [1.0, 0.5, 0.25], "retained": [0.5, 0.3, 0.1]}
    with pytest.raises(ConfigError, match=r"'primary_psd'.*must sum to 1, got 0.9"):
        validate_config(cfg)
    cfg["primary_psd"]["retained"] = [0.7, 0.4, -0.1]
    with pytest.raises(ConfigError, match=r"'primary_psd'.*negative mass fraction \(-0.1\)"):
        validate_config(cfg)


def test_duplicate_device_names_are_rejected(base):
    cfg = copy.deepcopy(base)
    cfg["circuit"]["devices"][1]["name"] = "grizzly"
    with pytest.raises(ConfigError, match="grizzly"):
        validate_config(cfg)


def test_yaml_exponent_without_dot_is_a_string_error(tmp_path, base):
    # PyYAML reads 1e6 as a string: the error must say so instead of failing later
    text = (
        (REPO / "config" / "config.yaml")
        .read_text()
        .replace("normal_stress_pa: 1.0e+6", "normal_stress_pa: 1e6")
    )
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.raises(
        ConfigError, match=r"'cave.nominal.normal_stress_pa' = '1e6': '1e6' is not of type 'number'"
    ):
        load_config(path)


def _schema_keys(props: dict, defs: dict, prefix: str = ""):
    for key, sub in props.items():
        if "$ref" in sub:
            sub = defs[sub["$ref"].rsplit("/", 1)[-1]] | sub
        yield prefix + key
        if sub.get("type") == "object" and "properties" in sub:
            yield from _schema_keys(sub["properties"], defs, f"{prefix}{key}.")


def test_config_readme_documents_every_key():
    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())
    readme = (REPO / "config" / "README.md").read_text()
    keys = [*_schema_keys(schema["properties"], schema["$defs"]), *schema["$defs"]["device"]["properties"]]
    missing = [key for key in keys if f"| `{key}` |" not in readme]
    assert not missing, f"config/README.md lacks {missing}"
    assert key_table() in readme, "config/README.md is stale: run python -m cavefrag.configdoc"
