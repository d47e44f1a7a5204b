"""The rows of ``benchmarks/stability_table.py`` that run LIGGGHTS: 1, a timestep past the critical time
(refused before running, or, with the check bypassed, the run fails with its ERROR); 8, a hung-up drawpoint
(the draw fails naming it, in a bounded loop)."""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

from stability_common import CI, Row, outcome, tiny_cave

from cavefrag.cave.runs import HangUpError, run_draw, run_settle
from cavefrag.config import load_config, validate_config
from cavefrag.liggghts.timestep import check_timestep
from cavefrag.shear_cell.runs import run_compaction
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params
from tests.stability_cases import (
    CAVE_BLOW_UP,
    CAVE_TIMESTEP_REFUSED,
    HANG_UP,
    SHEAR_BLOW_UP,
    SHEAR_TIMESTEP_REFUSED,
    TIMESTEP_REFUSED,
)

# -- 1 ---------------------------------------------------------------------------------------------


def timestep_rows(work: Path) -> list[Row]:
    cfg = load_config(CI)
    shear = ShearCellSetup.from_config(dem_params(cfg))
    bad_shear = copy.deepcopy(dem_params(cfg))
    bad_shear["shear_cell"]["timestep_s"] = 5e-5
    bad_cave = copy.deepcopy(cfg)
    bad_cave["cave"]["dem"]["timestep_s"] = 0.01
    cave = tiny_cave()

    def forced_shear() -> str:
        reckless = dataclasses.replace(shear, timestep_s=40 * shear.timestep_s)
        run_compaction(reckless, 24.8e3, work / "shear", work / "shear" / "compact.log")
        return "ran to the end"

    def forced_cave() -> str:
        reckless = dataclasses.replace(cave, timestep_s=30 * cave.timestep_s)
        (work / "cave_blow").mkdir()
        run_settle(reckless, work / "cave_blow", work / "cave_blow" / "settle.log")
        return "settled"

    refused = r"^ValueError: .*largest allowed timestep is"
    return [
        Row(
            "1 timestep",
            "shear cell setup",
            "shear_cell.timestep_s = 5e-5 s",
            "refused before running",
            outcome(lambda: str(ShearCellSetup.from_config(bad_shear))),
            SHEAR_TIMESTEP_REFUSED.node(),
            refused,
        ),
        Row(
            "1 timestep",
            "config validation (cave)",
            "cave.dem.timestep_s = 0.01 s",
            "refused before running",
            outcome(lambda: str(validate_config(bad_cave)) and "accepted"),
            CAVE_TIMESTEP_REFUSED.node(),
            r"^ConfigError: config key 'cave.dem.timestep_s' = 0.01: .*largest allowed",
        ),
        Row(
            "1 timestep",
            "LIGGGHTS shear cell, check bypassed",
            "40 × the timestep",
            "run fails with its ERROR",
            outcome(forced_shear),
            SHEAR_BLOW_UP.node(),
            r"^LiggghtsError: LIGGGHTS failed: ERROR",
        ),
        Row(
            "1 timestep",
            "LIGGGHTS cave settle, check bypassed",
            "30 × the timestep",
            "run fails with its ERROR",
            outcome(forced_cave),
            CAVE_BLOW_UP.node(),
            r"^LiggghtsError: LIGGGHTS failed: ERROR: Lost atoms",
        ),
        Row(
            "1 timestep",
            "check_timestep",
            "a critical time of inf (zero modulus)",
            "refused",
            outcome(lambda: str(check_timestep(1e-6, {"Rayleigh time": math.inf}, 0.2))),
            TIMESTEP_REFUSED.node("infinite-limit"),
            r"^ValueError: the Rayleigh time must be finite",
        ),
    ]


# -- 8 ---------------------------------------------------------------------------------------------


def hang_up_rows(work: Path) -> list[Row]:
    setup = tiny_cave()
    (work / "settle").mkdir()
    run_settle(setup, work / "settle", work / "settle.log")
    flowing = run_draw(setup, work / "settle", work / "ok", work / "ok.log")
    hung = dataclasses.replace(setup, extraction_height_m=0.01)

    def hang() -> str:
        try:
            run_draw(hung, work / "settle", work / "hung", work / "hung.log")
        except HangUpError as error:
            return f"HangUpError: {error} [{error.summary['events']} events run]"
        return "completed"

    node = HANG_UP.node()
    return [
        Row(
            "8 hang-up",
            "LIGGGHTS cave draw",
            "one drawpoint, 0.01 month",
            "completes",
            f"slowest drawpoint at month {flowing['slowest_month']:.3g} after {flowing['events']} events",
            node,
            r"^slowest drawpoint at month 0\.0[1-9]",
        ),
        Row(
            "8 hang-up",
            "LIGGGHTS cave draw",
            "the same, extraction zone empty (flow stopped)",
            "draw fails naming the drawpoint; bounded loop",
            outcome(hang),
            node,
            r"^HangUpError: the draw stopped after (\d+) of at most \1 events with drawpoint 0 at month 0 ",
        ),
    ]
