"""One validator style for scalar numbers (cavefrag.core.checks) and the strict YAML reader."""

from __future__ import annotations

import re

import numpy as np
import pytest

from cavefrag.core import checks
from cavefrag.core.yaml_strict import StrictYAMLError, read_yaml_strict

NAN, INF = float("nan"), float("inf")

REFUSED = [
    (checks.finite, ("x", NAN), "x must be a finite number, got nan"),
    (checks.finite, ("x", -INF), "x must be a finite number, got -inf"),
    (checks.finite, ("x", "15"), "x must be a finite number, got '15'"),
    (checks.finite, ("x", True), "x must be a finite number, got True"),
    (checks.finite, ("x", None), "x must be a finite number, got None"),
    (checks.finite, ("x", np.array([1.0])), "x must be a finite number, got array([1.])"),
    (checks.positive, ("xi", 0.0), "xi must be finite and > 0, got 0.0"),
    (checks.positive, ("xi", NAN), "xi must be finite and > 0, got nan"),
    (checks.positive, ("xi", INF), "xi must be finite and > 0, got inf"),
    (checks.positive, ("kn_n_per_m", -5), "kn_n_per_m must be finite and > 0, got -5"),
    (checks.non_negative, ("alpha_b", -0.5), "alpha_b must be finite and ≥ 0, got -0.5"),
    (checks.non_negative, ("alpha_b", INF), "alpha_b must be finite and ≥ 0, got inf"),
    (checks.in_range, ("dimension", 3.5, 0.0, 3.0), "dimension must be in [0, 3], got 3.5"),
    (checks.number, ("ratio", NAN), "ratio must be a finite number, got nan"),
]


@pytest.mark.parametrize(("check", "args", "message"), REFUSED, ids=[m for _, _, m in REFUSED])
def test_refused_with_name_and_value(check, args, message):
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        check(*args)


OPEN_ENDS = [
    (dict(low_open=True, high_open=True), 3.0, "dimension must be in (0, 3), got 3.0"),
    (dict(low_open=True, high_open=True), 0.0, "dimension must be in (0, 3), got 0.0"),
    (dict(low_open=False, high_open=True), 3.0, "dimension must be in [0, 3), got 3.0"),
    (dict(low_open=True, high_open=False), 0.0, "dimension must be in (0, 3], got 0.0"),
    (dict(low_open=True, high_open=True), NAN, "dimension must be in (0, 3), got nan"),
]


@pytest.mark.parametrize(("ends", "value", "message"), OPEN_ENDS, ids=[m for _, _, m in OPEN_ENDS])
def test_in_range_writes_the_interval(ends, value, message):
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        checks.in_range("dimension", value, 0.0, 3.0, **ends)


def test_upper_bound_only():
    with pytest.raises(ValueError, match=re.escape("tol must be finite and < 0.5, got 0.5")):
        checks.number("tol", 0.5, high=0.5, high_open=True)


def test_accepted_values_come_back_as_float():
    assert checks.finite("x", 3) == 3.0 and isinstance(checks.finite("x", 3), float)
    assert checks.positive("x", np.float64(2.5)) == 2.5
    assert checks.positive("x", np.array(2.5)) == 2.5  # 0-d arrays, as NumPy reductions give
    assert checks.non_negative("x", 0) == 0.0
    assert checks.in_range("x", 3.0, 0.0, 3.0) == 3.0  # closed by default
    assert checks.in_range("x", 1e-300, 0.0, 3.0, low_open=True) == 1e-300


def test_strict_yaml_syntax_error_is_one_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("mine:\n  name: [unclosed\n")
    with pytest.raises(StrictYAMLError) as info:
        read_yaml_strict(path)
    assert "\n" not in str(info.value)
    assert str(info.value).startswith(f"cannot read config {path}: ") and "line 3" in str(info.value)


def test_strict_yaml_missing_file(tmp_path):
    with pytest.raises(
        StrictYAMLError, match=re.escape(f"cannot read config {tmp_path / 'no.yaml'}: No such")
    ):
        read_yaml_strict(tmp_path / "no.yaml")


def test_strict_yaml_reads_like_safe_load(tmp_path):
    path = tmp_path / "ok.yaml"
    text = "\ufeffa: &x {b: 1.0e+6, c: 1e6}\nd: *x\ne: {<<: *x, b: 2.0}\nf: [.nan, .inf, null]\n"
    path.write_text(text, encoding="utf-8")
    data = read_yaml_strict(path)
    assert data["a"] == data["d"] == {"b": 1.0e6, "c": "1e6"}  # PyYAML: 1e6 without a dot is a string
    assert data["e"] == {"b": 2.0, "c": "1e6"}  # merge keys are not duplicates; the explicit key wins
    assert np.isnan(data["f"][0]) and data["f"][1] == INF and data["f"][2] is None
    assert read_yaml_strict(_empty(tmp_path)) is None


def _empty(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("# nothing\n")
    return path


def test_strict_yaml_duplicate_in_a_list_item(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text("devices:\n  - {name: a}\n  - name: b\n    type: bin\n    name: c\n")
    with pytest.raises(
        StrictYAMLError, match=re.escape("duplicate key 'devices[1].name' at line 5 (first at line 3)")
    ):
        read_yaml_strict(path)
