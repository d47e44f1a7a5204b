"""docs/schedule.md §3 as a planner runs it: its code turns a planning system's export into a schedule
that cavefrag reads, and the forecast's long table back into a table per drawpoint and period."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pandas as pd
import pytest

from cavefrag.cave.schedule_csv import read_schedule_csv

REPO = Path(__file__).resolve().parents[2]
EXPORT = """DrawpointID,start,end,tonnes
P12-03,2027-01-01,2027-07-02,36000
P12-04,2027-01-01,2027-07-02,18000
P12-03,2027-07-02,2028-01-01,30000
"""


@pytest.fixture
def in_tmp(tmp_path: Path):
    (tmp_path / "config" / "schedules").mkdir(parents=True)
    (tmp_path / "results" / "my_mine" / "forecast").mkdir(parents=True)
    (tmp_path / "pcbc_export.csv").write_text(EXPORT)
    pd.DataFrame(
        {
            "drawpoint": ["DP01", "DP01", "DP02", "DP02"],
            "period": ["00-06mo"] * 4,
            "period_start_month": 0.0,
            "period_end_month": 6.0,
            "quantity": ["p80", "tonnes", "p80", "tonnes"],
            "value": [1.17, 36000.0, 1.16, 18000.0],
            "unit": ["m", "t", "m", "t"],
        }
    ).to_csv(tmp_path / "results" / "my_mine" / "forecast" / "drawpoints_long.csv", index=False)
    here = Path.cwd()
    os.chdir(tmp_path)
    yield tmp_path
    os.chdir(here)


def test_the_planning_system_round_trip_of_the_docs_runs(in_tmp: Path) -> None:
    blocks = re.findall(r"```python\n(.*?)```", (REPO / "docs" / "schedule.md").read_text(), re.S)
    assert len(blocks) == 2
    namespace: dict = {}
    exec(blocks[0], namespace)  # export → schedule CSV
    rows = read_schedule_csv(in_tmp / "config" / "schedules" / "my_mine.csv")
    assert [(r.drawpoint, r.tonnes) for r in rows] == [(0, 36000.0), (1, 18000.0), (0, 30000.0)]
    assert rows[0].end_month == pytest.approx(182.0 / (365.25 / 12.0)) == rows[2].start_month
    exec(blocks[1], namespace)  # forecast → the planning system's import, keyed by its own IDs
    back = pd.read_csv(in_tmp / "pcbc_import.csv")
    assert back["drawpoint"].tolist() == ["P12-03", "P12-04"] and back["p80"].tolist() == [1.17, 1.16]
