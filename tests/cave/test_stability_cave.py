"""Stability of the cave DEM where it fails (issue 8 item 3): real LIGGGHTS on the tiny sector of
``tests/cave/tiny_sector.py`` (one drawpoint, 40 m of column), seconds each.

* a timestep far past the critical time, forced past :meth:`CaveSetup.check`, blows up and the run
  fails with LIGGGHTS's ERROR line; nothing is left that looks like a settled sector;
* a drawpoint whose flow stops (its extraction zone stays empty) ends the bounded draw loop and
  fails the draw with :class:`HangUpError` naming the drawpoint and its month.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from cavefrag.cave.runs import HangUpError, run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.liggghts.runner import LiggghtsError
from tests.cave.tiny_sector import setup_of, tiny_config

pytestmark = pytest.mark.liggghts
SHORT_DRAW = {"draw_months": 0.01, "event_steps": 50, "energy_every_steps": 50}
"""A hundredth of a month in events of 50 steps: a few elements, at most 138 events (< 1 s)."""


@pytest.fixture(scope="module")
def settled(tmp_path_factory: pytest.TempPathFactory) -> tuple[CaveSetup, Path]:
    setup = dataclasses.replace(setup_of(tiny_config()), **SHORT_DRAW)
    root = tmp_path_factory.mktemp("settled")
    run_settle(setup, root, root / "settle.log")
    return setup, root


def test_a_forced_timestep_far_past_the_critical_time_fails_with_the_liggghts_error(tmp_path: Path) -> None:
    setup = setup_of(tiny_config())
    reckless = dataclasses.replace(setup, timestep_s=30.0 * setup.timestep_s)  # bypasses check()
    with pytest.raises(ValueError, match="largest allowed timestep"):
        reckless.check()  # what from_config would have said
    with pytest.raises(LiggghtsError, match=r"LIGGGHTS failed: ERROR: Lost atoms.*\(log: .*settle\.log"):
        run_settle(reckless, tmp_path, tmp_path / "settle.log")
    assert "ERROR" in (tmp_path / "settle.log.screen").read_text()
    assert not (tmp_path / "settled.restart").exists()  # no restart for a draw to resume


def test_a_forced_timestep_blow_up_during_the_draw_fails_with_the_liggghts_error(
    settled: tuple[CaveSetup, Path], tmp_path: Path
) -> None:
    setup, root = settled
    reckless = dataclasses.replace(setup, timestep_s=10.0 * setup.timestep_s)
    with pytest.raises(LiggghtsError, match=r"LIGGGHTS failed: ERROR: Lost atoms"):
        run_draw(reckless, root, tmp_path, tmp_path / "draw.log")
    assert not (tmp_path / "drawn.restart").exists()


def test_a_drawpoint_whose_flow_stops_fails_the_draw_with_its_month(
    settled: tuple[CaveSetup, Path], tmp_path: Path
) -> None:
    setup, root = settled
    complete = run_draw(setup, root, tmp_path / "ok", tmp_path / "ok.log")  # the same draw flows
    assert complete["slowest_month"] >= setup.draw_months > 0.0
    assert complete["events"] < setup.max_events()
    # an extraction zone below the element centres stays empty: nothing is ever drawn
    # a month of draw: the event bound is far away, so the deck's idle-events stop must end it (after
    # 60 s of DEM time here; the default HANG_UP_IDLE_S is 600 s)
    hung = dataclasses.replace(setup, extraction_height_m=0.01, draw_months=1.0, hang_up_idle_s=60.0)
    n = hung.hang_up_idle_events()
    assert n < hung.max_events() / 4
    message = rf"after {n} events \(it stops when no element is drawn for {n} events in a row.* hung up"
    with pytest.raises(HangUpError, match=message) as error:
        run_draw(hung, root, tmp_path / "hung", tmp_path / "hung.log")
    summary = error.value.summary
    assert summary["events"] == n and summary["max_events"] == hung.max_events()
    assert summary["drawpoint_months"] == [0.0] and summary["drawn_kg_liggghts"] == 0.0
