"""Bad cave and measured-data input is refused before anything runs, naming the key and the value."""

from __future__ import annotations

from pathlib import Path

import pytest

from cavefrag.config import validate_config
from tests.config_cases import NAN, SCHEMA, base_config, number_keys, rejected

CAVE_NUMBERS = [
    key
    for key in [*number_keys(SCHEMA, "cave"), *number_keys(SCHEMA, "measured")]
    if not key.startswith(("cave.air_gap_table", "measured.synthetic", "cave.draw.rate_factors"))
]


@pytest.fixture(scope="module")
def base() -> dict:
    return base_config()


@pytest.mark.parametrize("key", CAVE_NUMBERS)
def test_every_cave_number_refuses_nan(base, key):
    cfg = validate_config(base)
    assert f"config key '{key}' = nan: must be a finite number" in rejected(cfg, key, NAN)


def test_the_cave_numbers_are_covered():
    assert {"cave.sector.column_height_m", "cave.dem.kn_n_per_m", "cave.zones.speed_m_per_month"} <= set(
        CAVE_NUMBERS
    )


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        (
            "cave.draw.rate_factors",
            [1.0, 2.0],
            "'cave.draw.rate_factors' = [1.0, 2.0]: 2 values but the sector has 1",
        ),
        (
            "cave.draw.rate_factors",
            [NAN, 1.0],
            "'cave.draw.rate_factors[0]' = nan: must be a finite number",
        ),
        ("cave.sector.opening_m", 18.0, "'cave.sector.opening_m' = 18.0: must be smaller than both"),
        ("cave.sector.boundary", "open", "'cave.sector.boundary' = 'open': 'open' is not one of"),
        ("cave.shear_efficiency_xi", "from_shear_cel", "'cave.shear_efficiency_xi' = 'from_shear_cel'"),
        ("cave.shear_efficiency_xi", 1.5, "'cave.shear_efficiency_xi' = 1.5"),
        ("cave.loading", "rebop", "'cave.loading' = 'rebop': 'rebop' is not one of ['dem', 'nominal']"),
        ("mine.report_months", [12.0, 6.0], "must be positive and increasing"),
        ("cave.air_gap_table", {"months": [0.0, 12.0, 6.0], "height_m": [10.0, 20.0, 30.0]}, "must increase"),
        (
            "cave.air_gap_table",
            {"months": [0.0, 6.0, 12.0], "height_m": [10.0, 20.0]},
            "2 heights for 3 months",
        ),
        ("measured.drawpoint", {"00-03mo": "x.csv"}, "not a reporting window of mine.report_months"),
        ("measured.drawpoint", {"first half": "x.csv"}, "'first half' does not match"),
        ("measured.xi_bounds", [0.1, 2.0], "2.0 is greater than the maximum of 1"),
        ("cave.draw.event_steps", 2.5, "2.5 is not of type 'integer'"),
        (
            "cave.sector.unknown_key",
            1.0,
            "Additional properties are not allowed ('unknown_key' was unexpected)",
        ),
    ],
)
def test_bad_cave_value_is_refused_with_key_and_value(base, key, value, message):
    assert message in rejected(base, key, value)


def test_a_cave_timestep_past_the_critical_time_is_refused_with_key_and_value(base):
    """The stability case of a timestep past the critical time (docs/design.md §10), before any deck."""
    assert "the largest allowed timestep is" in rejected(base, "cave.dem.timestep_s", 0.01)


def test_measured_file_that_is_not_there_is_refused(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    message = rejected(base, "measured.drawpoint", {"00-06mo": "sieving/dp.csv"})
    assert "config key 'measured.drawpoint.00-06mo' = 'sieving/dp.csv': no such file" in message


def test_measured_file_with_nan_is_refused_naming_row(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("dp.csv").write_text("size_m,passing\n1.0,0.9\n0.5,nan\n0.1,0.2\n")
    message = rejected(base, "measured.drawpoint", {"00-06mo": "dp.csv"})
    assert "config key 'measured.drawpoint.00-06mo' = 'dp.csv'" in message and "nan" in message


def test_good_measured_files_are_accepted(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("dp.csv").write_text("# sieved at the drawpoints\nsize_m,passing\n1.0,0.9\n0.5,0.6\n0.1,0.2\n")
    cfg = dict(
        base, measured={"drawpoint": {"00-06mo": "dp.csv", "06-12mo": "dp.csv"}, "sag_feed_csv": "dp.csv"}
    )
    assert validate_config(cfg)["measured"]["drawpoint"] == {"00-06mo": "dp.csv", "06-12mo": "dp.csv"}
