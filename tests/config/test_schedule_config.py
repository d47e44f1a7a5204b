"""``cave.draw.schedule_csv`` as a user meets it: every bad schedule refused in one line that names the
key, the file, the row and the value; the reporting windows follow the schedule; its content keys the draw."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from cavefrag.cave import memory
from cavefrag.cave.keys import CaveDemKeys
from cavefrag.config import ConfigError, validate_config
from tests.cave.schedules import write_schedule
from tests.config_cases import REPO, base_config

GOOD = [("DP01", 0.0, 6.0, 50000.0), ("DP01", 9.0, 12.0, 30000.0)]
HEADER = ("drawpoint", "period_start_month", "period_end_month", "tonnes")

BAD_SCHEDULES = {
    "unknown drawpoint": (
        [*GOOD, ("DP02", 0.0, 6.0, 100.0)],
        HEADER,
        r"row 4: drawpoint = 'DP02': the sector has 1 drawpoint\(s\) \(DP01–DP01",
    ),
    "overlapping periods": (
        [*GOOD, ("DP01", 4.0, 8.0, 100.0)],
        HEADER,
        r"row 4: DP01 months 4–8 overlap months 0–6 of row 2",
    ),
    "row numbers count blank lines": (
        [("DP01", 0.0, 6.0, 5.0), ("",), (",,,",), ("DP01", 6.0, 12.0, "x")],  # a blank line, empty cells
        HEADER,
        r"row 5: tonnes = 'x': not a number",
    ),
    "negative tonnes": ([("DP01", 0.0, 12.0, -5.0)], HEADER, r"row 2: tonnes = '-5\.0': negative"),
    "NaN tonnes": ([("DP01", 0.0, 12.0, "nan")], HEADER, r"row 2: tonnes = 'nan': not a finite number"),
    "tonnes not a number": ([("DP01", 0.0, 12.0, "lots")], HEADER, r"row 2: tonnes = 'lots': not a number"),
    "empty period": (
        [("DP01", 0.0, 12.0, 5.0), ("DP01", 12.0, 12.0, 5.0)],
        HEADER,
        r"row 3: period_end_month = '12\.0': not after period_start_month = 12",
    ),
    "negative month": ([("DP01", -1.0, 12.0, 5.0)], HEADER, r"row 2: period_start_month = '-1\.0': negative"),
    "not a drawpoint name": ([("Drawpoint 1", 0.0, 12.0, 5.0)], HEADER, r"row 2: drawpoint = 'Drawpoint 1'"),
    "no tonnes column": ([("DP01", 0.0, 12.0)], HEADER[:3], r"row 1: the header has no column tonnes"),
    "no rows": ([], HEADER, r"no rows below the header"),
    "draws nothing": ([("DP01", 0.0, 12.0, 0.0)], HEADER, r"every row has 0 tonnes"),
    "a window without ore": (
        [("DP01", 0.0, 6.0, 5000.0), ("DP01", 9.0, 12.0, 5000.0)],
        HEADER,
        r"no drawpoint draws in the reporting window of months 6–9",
    ),
    "shorter than the windows": (
        [("DP01", 0.0, 9.0, 5000.0)],
        HEADER,
        r"last period ends at month 9, before",
    ),
    "outruns the DEM's capacity": (
        [("DP01", 0.0, 6.0, 5.0e4), ("DP01", 6.0, 12.0, 5.0e9)],
        HEADER,
        r"row 3: period_end_month = 12: by then the sector has drawn 5e\+09 t .* more than the .* t whose "
        r"elements the DEM run can follow in 80 ?% of this machine's 16 GiB",
    ),
}


def scheduled(tmp_path: Path, rows, header=HEADER, **mine) -> dict:
    cfg = base_config()
    cfg["cave"].setdefault("draw", {})["schedule_csv"] = str(
        write_schedule(tmp_path / "plan.csv", rows, header)
    )
    cfg["mine"].update(mine)
    return cfg


@pytest.mark.parametrize("case", sorted(BAD_SCHEDULES))
def test_a_bad_schedule_is_refused_with_key_file_row_and_value(
    tmp_path: Path, case: str, monkeypatch
) -> None:
    rows, header, expected = BAD_SCHEDULES[case]
    monkeypatch.setattr(memory, "machine_memory_bytes", lambda: 16 * 2**30)  # any CI machine: 16 GiB
    months = {"shorter than the windows": [6, 12], "a window without ore": [6, 9, 12]}
    months = {"report_months": months[case]} if case in months else {}
    with pytest.raises(ConfigError) as info:
        validate_config(scheduled(tmp_path, rows, header, **months))
    message = str(info.value)
    assert message.startswith(f"config key 'cave.draw.schedule_csv' = '{tmp_path / 'plan.csv'}'"), message
    assert re.search(expected, message), message
    assert "\n" not in message


def test_a_missing_schedule_file_is_named(tmp_path: Path) -> None:
    cfg = base_config()
    cfg["cave"].setdefault("draw", {})["schedule_csv"] = str(tmp_path / "nowhere.csv")
    with pytest.raises(ConfigError, match=r"nowhere\.csv': no such file"):
        validate_config(cfg)


def test_a_schedule_and_rate_factors_together_are_refused(tmp_path: Path) -> None:
    cfg = scheduled(tmp_path, GOOD)
    cfg["cave"]["draw"]["rate_factors"] = [1.0]
    with pytest.raises(ConfigError, match="rate_factors is given too"):
        validate_config(cfg)


def test_reporting_windows_default_to_the_schedules_periods_unless_given(tmp_path: Path) -> None:
    assert validate_config(scheduled(tmp_path, GOOD))["mine"]["report_months"] == [6.0, 12.0]  # 6–9 idle
    assert validate_config(scheduled(tmp_path, GOOD, report_months=[12]))["mine"]["report_months"] == [12]
    assert validate_config(base_config())["mine"]["report_months"] == [6, 12]  # no schedule: the default


def test_the_schedules_content_keys_the_draw_not_the_settle(tmp_path: Path) -> None:
    first = CaveDemKeys.from_config(validate_config(scheduled(tmp_path, GOOD, report_months=[12])))
    changed = [GOOD[0], (*GOOD[1][:3], 31000.0)]
    second = CaveDemKeys.from_config(validate_config(scheduled(tmp_path, changed, report_months=[12])))
    assert first.settle_hash == second.settle_hash
    assert first.draw_hash != second.draw_hash


@pytest.mark.slow
def test_the_validator_prints_one_line_for_a_bad_schedule(tmp_path: Path) -> None:
    """`python -m cavefrag.validate` (what `make run` calls first) on a mine whose schedule is bad."""
    plan = write_schedule(tmp_path / "plan.csv", [("DP01", 0.0, 12.0, "nan")])
    config = tmp_path / "mine.yaml"
    config.write_text(f"base: {REPO / 'config' / 'config.yaml'}\ncave:\n  draw:\n    schedule_csv: {plan}\n")
    done = subprocess.run(
        [sys.executable, "-m", "cavefrag.validate", str(config)], cwd=REPO, capture_output=True, text=True
    )
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == [
        f"config error: config key 'cave.draw.schedule_csv' = '{plan}': row 2: tonnes = 'nan': "
        "not a finite number"
    ]
