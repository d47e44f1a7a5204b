"""A scheduled draw in real LIGGGHTS: the deck's clock is the schedule's, and each drawpoint delivers
its scheduled tonnes per period (within one element), idle where the schedule says so."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from cavefrag.cave.deck import DRAW_FILES, TEMPLATE, deck_values
from cavefrag.cave.draw_log import read_draw_log
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.schedule_csv import KG_PER_T, read_schedule_csv
from cavefrag.liggghts.decks import render_template
from tests.cave.schedules import write_schedule
from tests.cave.tiny_sector import setup_of, tiny_config

pytestmark = pytest.mark.liggghts

RATE_T = 300.0 * 365.25 / 12.0  # the CI mine's 300 t/day, per month
PLAN = [  # DP01 idle from 0.2 to 0.4 months; DP02 drawn twice as fast throughout
    ("DP01", 0.0, 0.2, 0.2 * RATE_T),
    ("DP01", 0.4, 0.6, 0.2 * RATE_T),
    ("DP02", 0.0, 0.6, 1.2 * RATE_T),
]


def scheduled_setup(tmp_path: Path):
    cfg = tiny_config()
    cfg["cave"]["sector"].update(drawpoints_x=2)
    cfg["cave"]["draw"]["schedule_csv"] = str(write_schedule(tmp_path / "schedule.csv", PLAN))
    cfg["mine"]["report_months"] = [0.2, 0.4, 0.6]
    return setup_of(cfg)


def test_the_decks_clock_is_the_schedules_inverse(tmp_path: Path) -> None:
    """The clock lines of the rendered draw deck, evaluated by LIGGGHTS, against M⁻¹ in Python."""
    setup = scheduled_setup(tmp_path)
    deck = render_template(TEMPLATE, "draw", deck_values(setup, DRAW_FILES))
    clocks = [
        line for line in deck.splitlines() if line.startswith(("variable clock_", "variable sector_clock"))
    ]
    masses = np.array(
        [0.0, 1.0e6, 0.2 * RATE_T * KG_PER_T - 1.0, 0.2 * RATE_T * KG_PER_T, 2.0e6, 5.0e6, 9.0e6]
    )
    probe = [
        "variable mass_total equal 0.0",
        "variable drawn_0 equal 0.0",
        "variable drawn_1 equal 0.0",
        *clocks,
    ]
    for m in masses:
        probe += [f"variable drawn_0 equal {float(m)!r}", f"variable mass_total equal {2.0 * float(m)!r}"]
        probe.append('print "CLOCK $(v_clock_0) $(v_clock_1) $(v_sector_clock)"')
    (tmp_path / "probe.in").write_text("\n".join(probe) + "\n")
    out = subprocess.run(
        ["liggghts", "-in", "probe.in", "-log", "none"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    values = np.array(
        [[float(v) for v in line.split()[1:]] for line in out.splitlines() if line.startswith("CLOCK")]
    )
    plans = setup.schedule.plans
    np.testing.assert_allclose(values[:, 0], plans[0].month_of(masses), rtol=1e-14)
    np.testing.assert_allclose(values[:, 1], plans[1].month_of(0.0 * masses), rtol=1e-14)
    np.testing.assert_allclose(values[:, 2], setup.schedule.sector().month_of(2.0 * masses), rtol=1e-14)
    assert values[3, 0] == pytest.approx(0.4)  # the idle period is jumped over


def test_a_scheduled_draw_delivers_each_period_and_idles_between(tmp_path: Path) -> None:
    setup = scheduled_setup(tmp_path)
    run_settle(setup, tmp_path, tmp_path / "settle.log")
    summary = run_draw(setup, tmp_path, tmp_path, tmp_path / "draw.log")
    log = read_draw_log(tmp_path / "drawn", setup.schedule).table
    element = log["mass_kg"].max()
    for row in read_schedule_csv(tmp_path / "schedule.csv"):
        own = log[
            (log["drawpoint"] == row.drawpoint) & log["month"].between(row.start_month, row.end_month, "left")
        ]
        assert abs(own["mass_kg"].sum() - row.tonnes * KG_PER_T) <= element, row
    dp1 = log[log["drawpoint"] == 0]
    assert not dp1["month"].between(0.2, 0.4, "neither").any()
    # DP01 idle while the sector clock ran on: no DP01 batch at a sector month within (0.2, 0.4)
    steps = np.sort(dp1["step"].unique())
    sector_months = read_draw_log(tmp_path / "drawn", setup.schedule).sector_month_before(steps)
    assert not np.any((sector_months > 0.2 + 0.02) & (sector_months < 0.4 - 0.02))
    assert summary["slowest_month"] >= setup.draw_months
