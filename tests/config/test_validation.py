"""Bad input gets a clear error before anything runs, never a wrong answer (one case per line).

Every message names the key and the value, in the style ``config key 'ore.a_pct' = nan: …``.
"""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from cavefrag import config as cfgmod
from cavefrag.comminution.checks import size_class_count
from cavefrag.config import ConfigError, load_config, validate_config
from cavefrag.core.stages import CAVE_STAGES, RESERVED_STAGES
from tests.config_cases import (
    BASE,
    INF,
    NAN,
    SCHEMA,
    base_config,
    number_keys,
    rejected,
)
from tests.stability_cases import TOO_MANY_SIZE_CLASSES


@pytest.fixture(scope="module")
def base() -> dict:
    return base_config()


# -- NaN and inf in any number --------------------------------------------------------------------

NON_FINITE = [
    ("cave.air_gap_m", NAN, "config key 'cave.air_gap_m' = nan: must be a finite number"),
    ("cave.air_gap_m", -INF, "config key 'cave.air_gap_m' = -inf: must be a finite number"),
    ("mine.rock_density_kg_m3", NAN, "config key 'mine.rock_density_kg_m3' = nan: must be a finite number"),
    ("mine.rock_density_kg_m3", INF, "config key 'mine.rock_density_kg_m3' = inf: must be a finite number"),
    ("mine.bulk_porosity", NAN, "config key 'mine.bulk_porosity' = nan: must be a finite number"),
    ("mine.draw_rate_t_per_day", NAN, "config key 'mine.draw_rate_t_per_day' = nan: must be a finite number"),
    ("mine.report_months[1]", NAN, "config key 'mine.report_months[1]' = nan: must be a finite number"),
    ("size_classes.ratio", NAN, "config key 'size_classes.ratio' = nan: must be a finite number"),
    ("primary_psd.x50_m", NAN, "config key 'primary_psd.x50_m' = nan: must be a finite number"),
    ("primary_psd.n", INF, "config key 'primary_psd.n' = inf: must be a finite number"),
    ("ore.a_pct", NAN, "config key 'ore.a_pct' = nan: must be a finite number"),
    ("ore.b_t_per_kwh", INF, "config key 'ore.b_t_per_kwh' = inf: must be a finite number"),
    ("ore.t_family.t10[2]", NAN, "config key 'ore.t_family.t10[2]' = nan: must be a finite number"),
    ("ore.t_family.t75[0]", NAN, "config key 'ore.t_family.t75[0]' = nan: must be a finite number"),
    ("ore.size_effect.e_min_j_per_kg", NAN, "config key 'ore.size_effect.e_min_j_per_kg' = nan: must be"),
    ("ore.hardin.strength_pa", NAN, "config key 'ore.hardin.strength_pa' = nan: must be a finite number"),
    ("ore.hardin.fractal_dimension", NAN, "config key 'ore.hardin.fractal_dimension' = nan: must be a"),
    ("cave.shear_efficiency_xi", NAN, "config key 'cave.shear_efficiency_xi' = nan: must"),
    ("cave.nominal.void_ratio", NAN, "config key 'cave.nominal.void_ratio' = nan: must be a finite number"),
    ("cave.nominal.normal_stress_pa", INF, "config key 'cave.nominal.normal_stress_pa' = inf: must be a"),
    ("circuit.devices[2].k1_m", NAN, "config key 'circuit.devices[2].k1_m' = nan: must be a finite number"),
    ("circuit.devices[0].oversize[0].t10_pct", NAN, "config key 'circuit.devices[0].oversize[0].t10_pct'"),
    ("circuit.devices[3].drop_height_m", INF, "config key 'circuit.devices[3].drop_height_m' = inf: must"),
]


@pytest.mark.parametrize(("key", "value", "message"), NON_FINITE, ids=[f"{k}={v}" for k, v, _ in NON_FINITE])
def test_non_finite_number_is_rejected_naming_key_and_value(base, key, value, message):
    assert message in rejected(base, key, value)


DEM_NUMBERS = [*number_keys(SCHEMA, "shear_cell"), *number_keys(SCHEMA, "numerics")]


@pytest.mark.parametrize("key", DEM_NUMBERS)
def test_every_shear_cell_and_numerics_number_refuses_nan(base, key):
    cfg = validate_config(base)  # defaults filled, so every key exists
    assert f"config key '{key}' = nan: must be a finite number" in rejected(cfg, key, NAN)


def test_every_shear_cell_and_numerics_number_is_covered():
    assert "shear_cell.kn_n_per_m" in DEM_NUMBERS and "numerics.slip_tolerance" in DEM_NUMBERS
    assert "shear_cell.study_xi.xi[0]" in DEM_NUMBERS


# -- an error is reported under the key that holds the bad value -----------------------------------


def test_t_family_row_error_is_reported_under_ore_t_family(base):
    message = rejected(base, "ore.t_family.t25", [4.8, 9.8, 15.0, 20.5, 60.0])
    assert message.startswith("config key 'ore.t_family': t_family is not monotone across sizes")
    assert "circuit" not in message


# -- device names that are workflow stages ---------------------------------------------------------

RESERVED = [
    ("circuit.devices[4].name", "sag_feed"),
    ("circuit.devices[1].name", "primary"),
    ("circuit.devices[1].name", "cave_impact"),
    ("circuit.devices[2].name", "cave_shear"),
    ("circuit.devices[3].name", "drawpoint"),
    ("circuit.devices[0].oversize[0].name", "drawpoint"),
]


@pytest.mark.parametrize(("key", "name"), RESERVED, ids=[f"{k}={n}" for k, n in RESERVED])
def test_device_named_like_a_workflow_stage_is_rejected(base, key, name):
    assert (
        f"config key '{key}' = '{name}': is the name of a workflow stage "
        "(reserved: primary, cave_impact, cave_shear, drawpoint, drawpoint_xi1, sag_feed)"
    ) in rejected(base, key, name)


@pytest.mark.parametrize("name", ["shear_cell", "cave"])
def test_mine_named_like_the_shared_dem_folder_is_rejected(base, name):
    assert (
        f"config key 'mine.name' = '{name}': results/{name}/ holds the DEM runs of every mine "
        "(reserved: shear_cell, cave)"
    ) in rejected(base, "mine.name", name)


def test_reserved_names_are_the_workflow_stages():
    assert RESERVED_STAGES == ("primary", *CAVE_STAGES, "drawpoint_xi1", "sag_feed")


def test_duplicate_device_name_names_both_keys(base):
    assert (
        "config key 'circuit.devices[1].name' = 'rock_breaker': duplicate device name "
        "(first used at circuit.devices[0].oversize[0].name)"
    ) in rejected(base, "circuit.devices[1].name", "rock_breaker")


# -- a table PSD larger than the top sieve ---------------------------------------------------------


def test_table_psd_above_top_sieve_is_rejected(base):
    table = {"model": "table", "size_m": [6.0, 1.0, 0.1], "retained": [0.2, 0.5, 0.3]}
    message = rejected(base, "primary_psd", table)
    assert "config key 'primary_psd.size_m[0]' = 6.0: must not exceed size_classes.top_m = 5.0" in message


def test_table_psd_at_top_sieve_is_accepted(base):
    cfg = copy.deepcopy(base)
    cfg["primary_psd"] = {"model": "table", "size_m": [5.0, 1.0, 0.1], "retained": [0.2, 0.5, 0.3]}
    # the base mine's uncertain x50 and n have no meaning for a table: refused until dropped (null)
    with pytest.raises(ConfigError, match=r"uncertainty.inputs.primary_psd.(n|x50_m).*set it to null"):
        validate_config(cfg)
    cfg["uncertainty"]["inputs"].update({"primary_psd.x50_m": None, "primary_psd.n": None})
    assert validate_config(cfg)["primary_psd"]["size_m"][0] == 5.0


# -- size-class count -------------------------------------------------------------------------------

CLASS_COUNTS = [
    ({"bottom_m": 5.0e-324}, "config key 'size_classes.bottom_m' = 5e-324: gives 2154 size classes"),
    ({"bottom_m": 1.0e-296, "ratio": 1.05}, "config key 'size_classes.bottom_m' = 1e-296: gives 14004 size"),
    (
        {"bottom_m": 1.0e-8, "ratio": 1.05},
        "config key 'size_classes.bottom_m' = 1e-08: gives 412 size classes",
    ),
]


@pytest.mark.parametrize(("classes", "message"), CLASS_COUNTS, ids=TOO_MANY_SIZE_CLASSES.ids())
def test_too_many_size_classes_are_rejected_before_allocation(base, classes, message):
    text = rejected(base, "size_classes", {"top_m": 5.0, **classes})
    assert message in text
    assert "more than the limit of 200" in text


def test_class_count_at_the_limit_is_accepted(base):
    cfg = copy.deepcopy(base)
    cfg["size_classes"] = {"top_m": 5.0, "bottom_m": 5.0 / 1.05**199, "ratio": 1.05}
    assert size_class_count(cfg["size_classes"]) == 200
    validate_config(cfg)


# -- input files -------------------------------------------------------------------------------------


def test_missing_lab_data_csv_is_rejected(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert (
        "config key 'attrition.lab_data_csv' = 'data/missing.csv': no such file "
        f"(relative to the working directory {tmp_path})"
    ) in rejected(base, "attrition", {"lab_data_csv": "data/missing.csv"})


def test_lab_data_csv_without_the_columns_is_rejected(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "lab.csv").write_text("strain,fraction\n0,1.0\n10,0.9\n")
    assert (
        "config key 'attrition.lab_data_csv' = 'lab.csv': laboratory data file 'lab.csv' lacks column(s)"
    ) in rejected(base, "attrition", {"lab_data_csv": "lab.csv"})


def test_lab_data_csv_that_is_a_directory_is_rejected(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "lab.csv").mkdir()
    assert "config key 'attrition.lab_data_csv' = 'lab.csv': not a readable file" in rejected(
        base, "attrition", {"lab_data_csv": "lab.csv"}
    )


def test_good_lab_data_csv_is_accepted(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "lab.csv").write_text("shear_strain,fraction_retained_largest_sieve\n0,1.0\n10,0.9\n")
    cfg = copy.deepcopy(base)
    cfg["attrition"] = {"lab_data_csv": "lab.csv"}
    assert validate_config(cfg)["attrition"]["lab_data_csv"] == "lab.csv"


# -- porosity and void ratio -------------------------------------------------------------------------


def test_void_ratio_is_derived_from_porosity_when_absent(base):
    cfg = copy.deepcopy(base)
    cfg["cave"]["nominal"].pop("void_ratio", None)
    cfg["mine"]["bulk_porosity"] = 0.4
    assert validate_config(cfg)["cave"]["nominal"]["void_ratio"] == pytest.approx(0.4 / 0.6, rel=1e-15)


def test_void_ratio_inconsistent_with_porosity_is_rejected(base):
    assert (
        "config key 'cave.nominal.void_ratio' = 0.7: inconsistent with mine.bulk_porosity = 0.35, "
        "which gives e = n/(1 − n) = 0.5385 (tolerance ± 0.005)"
    ) in rejected(base, "cave.nominal.void_ratio", 0.7)


def test_void_ratio_consistent_within_tolerance_is_kept(base):
    cfg = copy.deepcopy(base)
    cfg["cave"]["nominal"]["void_ratio"] = 0.54
    assert validate_config(cfg)["cave"]["nominal"]["void_ratio"] == 0.54


# -- reading config files strictly ---------------------------------------------------------------------


def _write(tmp_path: Path, text: str | bytes, name: str = "mine.yaml") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def test_non_utf8_config_file_names_file_and_byte_offset(tmp_path):
    raw = BASE.read_bytes().replace(b"porphyry block cave", b"porphyry block cav\xe9")
    path = _write(tmp_path, raw)
    offset = raw.index(b"\xe9")
    with pytest.raises(
        ConfigError, match=re.escape(f"cannot read config {path}: not UTF-8 at byte {offset}")
    ):
        load_config(path)


def test_duplicate_yaml_key_is_rejected_naming_key_and_line(tmp_path):
    text = BASE.read_text().replace("  a_pct: 62.0\n", "  a_pct: 62.0\n  a_pct: 70.0\n")
    path = _write(tmp_path, text)
    line = text.splitlines().index("  a_pct: 70.0") + 1
    with pytest.raises(
        ConfigError,
        match=re.escape(
            f"config {path}: duplicate key 'ore.a_pct' at line {line} (first at line {line - 1})"
        ),
    ):
        load_config(path)


def test_duplicate_key_inside_a_device_is_rejected(tmp_path):
    text = BASE.read_text().replace("name: ore_pass,", "name: ore_pass, name: pass2,")
    with pytest.raises(ConfigError, match=r"duplicate key 'circuit.devices\[1\].name' at line \d+"):
        load_config(_write(tmp_path, text))


def test_top_level_list_is_rejected(tmp_path):
    with pytest.raises(ConfigError, match="must be a mapping of sections, got list"):
        load_config(_write(tmp_path, "- mine\n- ore\n"))


def test_several_files_merge_like_snakemake(tmp_path):
    dropped = ", ".join(
        f"circuit.{key}: null"
        for key in ("grizzly.d50c_m", *(f"gyratory.{k}" for k in ("k1_m", "k2_m", "t10_pct")))
    )
    overlay = _write(
        tmp_path,
        "mine: {name: overlay}\nore: {a_pct: 70.0}\ncircuit: {devices: [{type: bin, name: b}]}\n"
        f"uncertainty: {{inputs: {{{dropped}}}}}\n",  # the base's inputs on devices this circuit lacks
    )
    cfg = load_config(BASE, overlay)
    assert cfg["mine"]["name"] == "overlay" and cfg["mine"]["rock_density_kg_m3"] == 2700.0  # recursive
    assert cfg["ore"]["a_pct"] == 70.0 and cfg["ore"]["b_t_per_kwh"] == 0.9
    assert cfg["circuit"]["devices"] == [{"type": "bin", "name": "b"}]  # lists are replaced, not merged


def test_merge_order_is_later_file_wins(tmp_path):
    one = _write(tmp_path, "ore: {a_pct: 70.0}\n", "one.yaml")
    two = _write(tmp_path, "ore: {a_pct: 71.0}\n", "two.yaml")
    assert load_config(BASE, one, two)["ore"]["a_pct"] == 71.0
    assert load_config(BASE, two, one)["ore"]["a_pct"] == 70.0


def test_error_in_a_later_file_is_found(tmp_path):
    overlay = _write(tmp_path, "ore:\n  a_pct: 70.0\n  a_pct: 71.0\n")
    with pytest.raises(
        ConfigError, match=re.escape(f"config {overlay}: duplicate key 'ore.a_pct' at line 3")
    ):
        load_config(BASE, overlay)


# -- the Snakemake entry point --------------------------------------------------------------------------


def test_workflow_config_without_configfile_tells_what_to_pass():
    with pytest.raises(ConfigError, match=re.escape("pass --configfile config/config.yaml")):
        cfgmod.validate_workflow_config({}, [])


def test_workflow_config_fills_defaults_in_place(base, tmp_path):
    raw = copy.deepcopy(base)
    del raw["size_classes"]
    path = _write(tmp_path, yaml.safe_dump(raw))
    config = copy.deepcopy(raw)  # what Snakemake made of the file
    cfgmod.validate_workflow_config(config, [path])
    assert config == cfgmod.load_config(path)
    assert config["size_classes"]["top_m"] == 4.0
    assert config["shear_cell"]["particles"] == 1500
    assert math.isclose(config["cave"]["nominal"]["void_ratio"], 0.35 / 0.65)  # derived from porosity


def test_workflow_config_error_is_one_line(base):
    config = copy.deepcopy(base)
    with pytest.raises(ConfigError) as info:  # a --config override merges on top of the files
        cfgmod.validate_workflow_config(config, [str(BASE)], {"ore": {"a_pct": 162.0}})
    assert str(info.value) == "config key 'ore.a_pct' = 162.0: 162.0 is greater than the maximum of 100"


def test_workflow_config_rereads_files_strictly(base, tmp_path):
    path = _write(tmp_path, BASE.read_text().replace("  a_pct: 62.0\n", "  a_pct: 62.0\n  a_pct: 70.0\n"))
    config = copy.deepcopy(base)  # what Snakemake made of the file: last key wins
    with pytest.raises(ConfigError, match=re.escape("duplicate key 'ore.a_pct'")):
        cfgmod.validate_workflow_config(config, [path])


@pytest.mark.workflow
def test_snakemake_shows_the_one_line_message(tmp_path):
    (tmp_path / "Snakefile").write_text(
        "from cavefrag.config import validate_workflow_config\n\n"
        "validate_workflow_config(config, workflow.configfiles)\n\n\n"
        "rule all:\n    input: []\n"
    )
    bad = _write(tmp_path, BASE.read_text().replace("a_pct: 62.0", "a_pct: 162.0"), "bad.yaml")
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--configfile", str(bad)],
        cwd=tmp_path, capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip
    out = done.stdout + done.stderr
    assert done.returncode != 0
    assert "config key 'ore.a_pct' = 162.0: 162.0 is greater than the maximum of 100" in out
    assert "Failed validating" not in out and "On instance" not in out


# -- the last bad inputs: deep nesting, an oversize size above the top sieve, elements too large ---


def nested_oversize(levels: int) -> dict:
    """A grizzly whose oversize circuit holds a grizzly … ``levels`` deep, a rock breaker at the end."""
    top = {"type": "grizzly", "name": "grizzly", "d50c_m": 1.0, "alpha": 4.0, "bypass": 0.02}
    node = top
    for level in range(1, levels):
        inner = {"type": "grizzly", "name": f"grizzly_{level}", "d50c_m": 1.0, "alpha": 4.0}
        node["oversize"], node = [inner], inner
    node["oversize"] = [
        {"type": "crusher", "name": "breaker", "k1_m": 0.6, "k2_m": 1.1, "k3": 2.3, "t10_pct": 5.0}
    ]
    return top


def test_a_150_level_oversize_circuit_gets_one_line_naming_its_key_not_a_recursion_error(base):
    cfg = copy.deepcopy(base)
    cfg["circuit"]["devices"][0] = nested_oversize(150)
    message = rejected(cfg, "mine.name", "deep")
    assert message.startswith("config key 'circuit.devices[0]" + ".oversize[0]" * 10 + ".oversize'")
    assert "nested more than 24 sections and lists deep" in message and "\n" not in message


def test_ten_nested_oversize_circuits_are_within_the_limit(base):
    cfg = copy.deepcopy(base)
    cfg["circuit"]["devices"][0] = nested_oversize(10)
    validate_config(cfg)


def test_oversize_size_at_or_above_the_top_sieve_is_rejected(base):
    top = base["size_classes"]["top_m"]
    assert rejected(base, "cave.oversize_m", float(top)) == (
        f"config key 'cave.oversize_m' = {float(top)!r}: must be below the top sieve ({top:g} m, "
        "size_classes.top_m): nothing is coarser, so the % oversize would always be 0"
    )


def test_elements_too_large_for_the_spacing_are_reported_under_the_element_radius(base):
    message = rejected(base, "cave.sector.element_radius_m", 2.5)
    assert message.startswith("config key 'cave.sector.element_radius_m' = 2.5: the DEM opening must be")
    assert "(17.2 m, for the opening_m of 4.5 m)" in message and "spacing of 15 m" in message


@pytest.mark.parametrize("bounds", [[0.5, 0.01], [0.05, 0.05]], ids=["reversed", "equal"])
def test_reversed_or_equal_xi_bounds_are_rejected(base, bounds):
    message = rejected(base, "measured.xi_bounds", bounds)
    assert message == f"config key 'measured.xi_bounds' = {bounds!r}: must be [low, high] with low < high"


def test_a_measured_file_in_millimetres_under_size_m_is_rejected_with_the_hint(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("dp.csv").write_text("size_m,passing\n2000,0.95\n500,0.6\n100,0.2\n", encoding="utf-8")
    message = rejected(base, "measured.drawpoint", {"00-06mo": "dp.csv"})
    assert message.startswith("config key 'measured.drawpoint.00-06mo' = 'dp.csv': dp.csv: row 1 (line 2): ")
    assert "size_m = 2000.0: 2000.0 is greater than the maximum of 20" in message
    assert "name the column size_mm" in message


GOOD_SIEVING = "size_mm,passing_pct\n1000,95\n500,60\n100,20\n"


def test_several_campaigns_per_window_are_read_in_order(base, tmp_path, monkeypatch):
    from cavefrag.hybrid.checks import measured_campaigns

    monkeypatch.chdir(tmp_path)
    for name in ("a.csv", "b.csv", "c.csv"):
        Path(name).write_text(GOOD_SIEVING, encoding="utf-8")
    cfg = copy.deepcopy(base)
    cfg["measured"] = {"drawpoint": {"00-06mo": ["a.csv", "b.csv"], "06-12mo": "c.csv"}}
    done = validate_config(cfg)
    assert measured_campaigns(done["measured"]) == [
        ("00-06mo", "a.csv"),
        ("00-06mo", "b.csv"),
        ("06-12mo", "c.csv"),
    ]


def test_a_missing_file_in_a_campaign_list_is_named_with_its_place(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("a.csv").write_text(GOOD_SIEVING, encoding="utf-8")
    message = rejected(base, "measured.drawpoint", {"00-06mo": ["a.csv", "gone.csv"]})
    assert message.startswith("config key 'measured.drawpoint.00-06mo[1]' = 'gone.csv': no such file")


def test_a_fitted_input_without_a_prior_is_rejected_and_the_default_skips_it(base):
    from cavefrag.hybrid.checks import fit_with_keys

    no_x50 = copy.deepcopy(base)
    no_x50["uncertainty"]["inputs"]["primary_psd.x50_m"] = None
    message = rejected(no_x50, "measured.fit_with", ["primary_psd.x50_m"])
    assert "primary_psd.x50_m needs a distribution in uncertainty.inputs" in message
    assert fit_with_keys(validate_config(no_x50)) == ["ore.hardin.strength_pa"]  # null: those with a prior
    both = ["primary_psd.x50_m", "ore.hardin.strength_pa"]
    assert fit_with_keys(validate_config(copy.deepcopy(base))) == both
