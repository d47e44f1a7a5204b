"""Progress lines of long runs: when they come, what they say (done, rate, ETA), from a fake clock."""

from __future__ import annotations

import logging

import pytest

from cavefrag.cave.progress import DrawProgress
from cavefrag.core.progress import Progress, ThermoProgress, format_duration


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_line_at_every_step_and_at_the_end_with_a_linear_eta():
    clock = Clock()
    progress = Progress("histories", 40, "samples", 10, clock)
    lines = []
    for done in range(1, 41):
        clock.now += 2.0  # 2 s a sample
        lines.append(progress.update(done))
    said = [line for line in lines if line]
    assert len(said) == 4 and lines[9] and lines[39]  # at 10, 20, 30, 40
    assert said[0] == "histories: 10 of 40 samples (25 %), elapsed 20 s, ETA 1 min 00 s"
    assert said[-1].endswith("(100 %), elapsed 1 min 20 s, ETA 0 s")


def test_a_jump_past_several_steps_gives_one_line():
    progress = Progress("draw", 12.0, "months", 1.0, Clock())
    assert progress.update(0.5) is None
    assert progress.update(3.7) is not None
    assert progress.update(3.9) is None and progress.update(4.0) is not None


def test_a_run_past_its_planned_total_never_says_more_done_than_the_total():
    """The settle runs in whole chunks, so its last step can pass the planned steps."""
    line = Progress("cave settle", 46_593, "steps", 4_659.3, Clock()).update(46_637)
    assert line.startswith("cave settle: 46 637 of 46 637 steps (100 %)")


def test_bad_totals_are_refused():
    with pytest.raises(ValueError, match="must be positive"):
        Progress("x", 0, "steps", 1)


def test_durations():
    assert format_duration(5.2) == "5 s"
    assert format_duration(185) == "3 min 05 s"
    assert format_duration(3725) == "1 h 02 min"
    assert format_duration(float("nan")) == "?"


def test_draw_progress_reads_the_deck_lines_and_reports_months_elements_and_rate(caplog):
    clock = Clock()
    draw = DrawProgress(12.0, 800, clock)
    caplog.set_level(logging.INFO, logger="cavefrag.core.progress")
    clock.now += 10.0
    assert draw.line("Step Atoms KinEng\n") is None
    assert draw.line("CAVEFRAG progress 30 0.8 500 8000\n") is None  # below a month
    clock.now += 10.0
    line = draw.line("CAVEFRAG progress 40 1.02 640 8010\n")
    assert line == (
        "cave draw: 1.02 of 12 months (8 %), 640 elements drawn (event 40), "
        "6.4e+05 atom-steps/s, elapsed 20 s, ETA 3 min 35 s"
    )
    assert line in caplog.text


def test_thermo_progress_counts_steps_from_the_first_row():
    screen = [
        "Setting up run ...\n",
        "Step Atoms KinEng v_sigma_n cpu \n",
        "    5000      300  1.2e-05  24800.1  0 \n",
        "    7000      300  1.2e-05  24811.3  0.5 \n",
        "WARNING: something 123\n",
        "   15000      300  1.1e-05  24790.2  2.5 \n",
        "Loop time of 2.5 on 1 procs for 10000 steps with 300 atoms\n",
        "  20000  300  1 1 1\n",  # not a thermo row any more
    ]
    thermo = ThermoProgress("shear run", 10000, Clock())
    said = [line for line in map(thermo.line, screen) if line]
    assert [s.split(" (")[0] for s in said] == [
        "shear run: 2 000 of 10 000 steps",
        "shear run: 10 000 of 10 000 steps",
    ]
