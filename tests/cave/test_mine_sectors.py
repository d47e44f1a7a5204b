"""Real LIGGGHTS, 2 MPI ranks: every shipped mine's sector (its geometry, element size, density, draw
rates and the schema's draw speed in DEM time) on a short column, drawn for a fraction of a month,
without a lost element; and the R = 1.25 m study sector that used to lose one. Elements are counted
in and out: settled + topped up = drawn + left, exactly."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cavefrag.cave.deck import layer_size
from cavefrag.cave.draw_log import read_draw_log
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.runs import run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config
from cavefrag.core.schema import load_schema

pytestmark = pytest.mark.liggghts
REPO = Path(__file__).resolve().parents[2]
MINE_FILES = sorted((REPO / "config" / "mines").glob("*.yaml"))
MINES = ["config/config.yaml", *(str(path.relative_to(REPO)) for path in MINE_FILES)]
SHORT_COLUMN = {"column_height_m": 30.0}
STUDY_SECTOR_R125 = {"drawpoints_x": 1, "drawpoints_y": 1, "element_radius_m": 1.25, "column_height_m": 30.0}


def short_copy(mine: str, sector: dict) -> dict:
    cfg = load_config(REPO / mine)
    cfg["cave"]["sector"].update(sector)
    # one drawpoint cell: 30 s of settle (20 s left the base force drifting 3.9 % on the default cell)
    cfg["cave"]["dem"].update(settle_s=30.0, ranks=2)
    cfg["cave"]["draw"]["warm_up_columns"] = 0.0  # a short draw: the sector's flow, not a mature cave
    cfg["mine"]["report_months"] = [0.05]
    return cfg


def schema_default(section: str, key: str) -> float:
    return load_schema()["properties"]["cave"]["properties"][section]["properties"][key]["default"]


def schema_draw_speed_steps(cfg: dict) -> int:
    """The steps an event takes at the schema's draw speed in DEM time: the schema's event_steps at
    its K_n, × √(K_n / the schema's K_n) (the timestep falls as 1/√K_n; docs/cave.md §Contacts)."""
    ratio = cfg["cave"]["dem"]["kn_n_per_m"] / schema_default("dem", "kn_n_per_m")
    return round(schema_default("draw", "event_steps") * math.sqrt(ratio))


def test_every_shipped_mine_draws_at_the_schema_speed_in_dem_time():
    """A mine may pin event_steps only as its stiffer K_n requires (deep_strong: 4 × K_n, 2 × steps)."""
    for mine in MINES:
        cfg = load_config(REPO / mine)
        assert cfg["cave"]["draw"]["event_steps"] == schema_draw_speed_steps(cfg), mine
        if "event_steps" in (REPO / mine).read_text():
            assert cfg["cave"]["dem"]["kn_n_per_m"] != schema_default("dem", "kn_n_per_m"), mine


@pytest.mark.parametrize(
    ("mine", "sector"),
    [*((mine, SHORT_COLUMN) for mine in MINES), ("config/config.yaml", STUDY_SECTOR_R125)],
    ids=[*(Path(m).stem for m in MINES), "study_sector_R1.25"],
)
def test_the_sector_draws_without_losing_an_element(mine, sector, tmp_path):
    cfg = short_copy(mine, sector)
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    assert setup.event_steps == schema_draw_speed_steps(cfg)  # the schema's speed in DEM time
    (tmp_path / "settle").mkdir()
    settled = run_settle(setup, tmp_path / "settle", tmp_path / "settle.log", ranks=2)
    summary = run_draw(setup, tmp_path / "settle", tmp_path / "draw", tmp_path / "draw.log", ranks=2)
    log = read_draw_log(tmp_path / "draw" / "drawn", setup.schedule).table
    assert summary["slowest_month"] >= 0.05
    inserted = summary["top_up_layers"] * layer_size(setup)
    assert settled["elements"] + inserted == len(log) + summary["remaining_elements"]
    assert len(np.unique(log["id"])) == len(log)
    np.testing.assert_allclose(log["mass_kg"].sum(), summary["drawn_kg_liggghts"], rtol=1e-6)
