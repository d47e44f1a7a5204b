"""Deck rendering: only checked numbers, fixed-choice names and safe paths reach a LIGGGHTS deck."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import pytest

from cavefrag.config import ConfigError, load_config, merge_config_files, validate_config
from cavefrag.liggghts.decks import (
    Choice,
    DeckPath,
    Records,
    format_slot,
    render,
    render_template,
    write_deck,
)
from cavefrag.shear_cell.setup import (
    COMPACT_FILES,
    SHEAR_FILES,
    TEMPLATE,
    ShearCellSetup,
    deck_values,
    dem_params,
)

REPO = Path(__file__).resolve().parents[2]
CI_FILES = (REPO / "config" / "ci.yaml",)  # the CI overlay (its base: config.yaml)
INJECTION = "0.5\nshell rm -rf /"


@pytest.fixture(scope="module")
def setup() -> ShearCellSetup:
    cfg = load_config(*CI_FILES)
    return ShearCellSetup.from_config(dem_params(cfg))


def test_injection_in_config_is_rejected_before_any_deck(tmp_path):
    cfg = merge_config_files(CI_FILES)
    cfg["shear_cell"]["friction"] = INJECTION
    with pytest.raises(
        ConfigError, match=r"'shear_cell.friction' = '0.5\\nshell rm -rf /': .* is not of type 'number'"
    ):
        validate_config(cfg)
    assert list(tmp_path.iterdir()) == []


def test_injection_reaching_a_slot_is_rejected_and_no_deck_is_written(tmp_path, setup):
    values = deck_values(setup, 24.8e3, COMPACT_FILES)
    values["friction"] = INJECTION  # as if a raw config string got through
    deck = tmp_path / "compact.in"
    with pytest.raises(ValueError, match="deck slot 'friction' needs a number, got str"):
        write_deck(deck, render_template(TEMPLATE, "compact", values))
    assert not deck.exists()


@pytest.mark.parametrize("bad", [True, float("nan"), float("inf"), "1.0", None, [1.0]])
def test_slots_take_finite_numbers_only(bad):
    with pytest.raises(ValueError, match="deck slot 'x'"):
        format_slot("x", bad)


@pytest.mark.parametrize("path", ["../etc/passwd", "/abs/path", "a b", "x;shell", "post/$(rm)", "a\nb"])
def test_deck_paths_must_be_plain_relative(path):
    with pytest.raises(ValueError, match="deck path"):
        DeckPath(path)


def test_choices_come_from_the_fixed_list():
    assert Choice("hertz", ("hooke/stiffness", "hertz")).value == "hertz"
    with pytest.raises(ValueError, match="not one of the allowed names"):
        Choice("hertz shell ls", ("hooke/stiffness", "hertz"))


def test_numbers_keep_full_precision():
    assert float(format_slot("dt", 1.0 / 3.0)) == 1.0 / 3.0
    assert format_slot("n", 7) == "7"


def test_missing_slot_and_unknown_section_are_errors():
    text = "#@section a\nrun {{steps}}\n#@include b\n#@section b\ntimestep {{dt}}\n"
    assert render(text, "a", {"steps": 10, "dt": 1e-6}) == "run 10\ntimestep 1e-06\n"
    with pytest.raises(ValueError, match=r"needs values for \['dt'\]"):
        render(text, "a", {"steps": 10})
    with pytest.raises(ValueError, match="no section 'c'"):
        render(text, "c", {})


@pytest.mark.parametrize(("section", "files"), [("compact", COMPACT_FILES), ("shear", SHEAR_FILES)])
def test_rendered_shear_cell_decks_are_complete(setup, section, files):
    deck = render_template(TEMPLATE, section, deck_values(setup, 24.8e3, files, shear_steps=100))
    assert "{{" not in deck and "#@" not in deck
    assert "shell" not in deck
    assert re.search(r"^thermo_modify lost error", deck, re.M)
    assert re.search(r"^fix ts_check all check/timestep/gran .* error yes$", deck, re.M)


def test_timestep_above_the_rayleigh_limit_is_refused_with_the_largest_allowed(setup):
    cfg = load_config(*CI_FILES)
    shear = copy.deepcopy(cfg["shear_cell"]) | {"timestep_s": 1e-4}
    with pytest.raises(
        ValueError,
        match=r"timestep 0.0001 s exceeds 0.1 x the Rayleigh time .* largest allowed timestep is 4.9\d*e-06",
    ):
        ShearCellSetup.from_config({"shear_cell": shear, "numerics": cfg["numerics"]})


LOOP_TEMPLATE = """#@section cave
#@for dp in drawpoints
region dp_{{dp.id}} block {{dp.x_lo_m}} {{dp.x_hi_m}} 0 {{width_m}} units box
#@for side in sides
fix wall_{{dp.id}}_{{side.id}} all wall/gran model {{side.model}}
#@end
#@end
run {{steps}}
"""


def drawpoints(*x_lo: float) -> Records:
    return Records([{"id": i, "x_lo_m": x, "x_hi_m": x + 4.5} for i, x in enumerate(x_lo)])


def test_a_loop_repeats_its_lines_once_per_record_with_that_records_values():
    sides = Records([{"id": 1, "model": Choice("hertz", ("hertz", "hooke"))}])
    deck = render(LOOP_TEMPLATE, "cave", {"drawpoints": drawpoints(0.0, 15.0, 30.0), "sides": sides,
                                          "width_m": 18.0, "steps": 100})  # fmt: skip
    assert re.findall(r"^region .*$", deck, re.M) == [
        "region dp_0 block 0.0 4.5 0 18.0 units box",
        "region dp_1 block 15.0 19.5 0 18.0 units box",
        "region dp_2 block 30.0 34.5 0 18.0 units box",
    ]
    assert re.findall(r"^fix .*$", deck, re.M) == [
        f"fix wall_{i}_1 all wall/gran model hertz" for i in range(3)
    ]
    assert "#@" not in deck and "{{" not in deck and deck.endswith("run 100\n")


def test_an_empty_loop_renders_nothing():
    deck = render(LOOP_TEMPLATE, "cave", {"drawpoints": Records([]), "sides": Records([]), "width_m": 1.0,
                                          "steps": 1})  # fmt: skip
    assert deck == "run 1\n"


@pytest.mark.parametrize("bad", [INJECTION, "hertz", float("nan"), True, None])
def test_record_fields_take_checked_values_only(bad):
    with pytest.raises(ValueError, match=r"deck slot '\[1\]\.x_lo_m'"):
        Records([{"x_lo_m": 0.0}, {"x_lo_m": bad}])


@pytest.mark.parametrize(
    ("template", "values", "message"),
    [
        ("#@section s\n#@for dp in dps\nx {{dp.y}}\n#@end\n", {"dps": drawpoints(0.0)}, "have no field 'y'"),
        ("#@section s\nx {{dp.id}}\n", {}, r"'dp.id' is used outside its #@for loop"),
        ("#@section s\n#@for dp in dps\nx {{dp.id}}\n", {"dps": drawpoints(0.0)}, "has no #@end"),
        ("#@section s\nx 1\n#@end\n", {}, "#@end without a #@for"),
        ("#@section s\n#@for dp in dps\n#@end\n", {"dps": 3}, "needs Records, got int"),
        ("#@section s\nx {{dps}}\n", {"dps": drawpoints(0.0)}, "use it in a #@for loop"),
        ("#@section s\n#@for dp in dps\n#@end\n", {}, r"needs values for \['dps'\]"),
    ],
)
def test_loop_mistakes_are_errors_before_a_deck_exists(template, values, message):
    with pytest.raises(ValueError, match=message):
        render(template, "s", values)


def test_records_need_the_same_fields_in_every_row():
    with pytest.raises(ValueError, match=r"record 1 has fields \['x'\], record 0 has \['id', 'x'\]"):
        Records([{"id": 0, "x": 1.0}, {"x": 2.0}])
