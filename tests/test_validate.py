"""`python -m cavefrag.validate`, the check `make run` runs before Snakemake (as a user meets it)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from cavefrag.config import load_config, validate_config
from cavefrag.validate import cave_cost_lines
from tests.cave.schedules import write_schedule

REPO = Path(__file__).resolve().parents[1]


def validate(*paths: str | Path) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "cavefrag.validate", *map(str, paths)]
    return subprocess.run(command, cwd=REPO, capture_output=True, text=True, check=False, timeout=60)


@pytest.mark.slow
def test_shipped_configs_pass():
    for files in (["config/config.yaml"], ["config/ci.yaml"], ["config/config.yaml", "config/ci.yaml"],
                  ["config/mines/deep_strong.yaml"], ["config/mines/shallow_weak.yaml"],
                  ["config/mines/scheduled_panel.yaml"]):  # fmt: skip
        done = validate(*files)
        assert done.returncode == 0 and done.stdout.startswith("config ok: mine"), done.stderr


def test_non_utf8_file_gives_one_line_naming_the_file_not_a_traceback(tmp_path):
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes((REPO / "config" / "config.yaml").read_bytes().replace(b"example_cave", b"caf\xe9"))
    done = validate(bad)
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == [
        f"config error: cannot read config {bad}: not UTF-8 at byte {bad.read_bytes().index(0xE9)} "
        "(0xe9, invalid continuation byte); save the file as UTF-8"
    ]


def test_overlay_without_its_base_is_not_a_mine(tmp_path):
    overlay = tmp_path / "ci.yaml"
    overlay.write_text("\n".join(line for line in (REPO / "config" / "ci.yaml").read_text().splitlines()
                                 if not line.startswith("base:")))  # fmt: skip
    done = validate(overlay)
    assert done.returncode == 1
    assert "config error: config key '<top level>': 'primary_psd' is a required property" in done.stderr


def test_the_validator_warns_of_periods_smaller_than_one_extraction(tmp_path):
    """DP01's 300 t month is less than the ≈ 850 t an extraction of the default sector draws."""
    plan = write_schedule(tmp_path / "plan.csv", [("DP01", 0.0, 11.0, 50000.0), ("DP01", 11.0, 12.0, 300.0)])
    cfg = load_config(REPO / "config" / "config.yaml")
    cfg["cave"]["draw"]["schedule_csv"] = str(plan)
    lines = cave_cost_lines(validate_config(cfg))
    assert lines[-2].startswith(f"  schedule {plan}: 2 periods of 1 drawpoint(s); an extraction draws about")
    assert lines[-1].startswith("  warning: 1 period(s) plan less than one extraction (e.g. row 3, 300 t)")
    cfg["cave"]["draw"]["schedule_csv"] = None
    assert not any("schedule" in line for line in cave_cost_lines(validate_config(cfg)))
