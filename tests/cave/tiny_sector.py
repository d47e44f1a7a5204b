"""The tiny cave sector of the LIGGGHTS tests (``tests/cave/test_cave_liggghts.py``,
``tests/cave/test_stability_cave.py``): the CI config cut down to one drawpoint under 40 m of caved
column, a 20 s settle and two report months, and the :class:`CaveSetup` of a config."""

from __future__ import annotations

from pathlib import Path

from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config

REPO = Path(__file__).resolve().parents[2]


def tiny_config(boundary: str = "periodic") -> dict:
    cfg = load_config(REPO / "config" / "ci.yaml")
    cfg["cave"]["sector"].update(drawpoints_x=1, drawpoints_y=1, column_height_m=40.0, boundary=boundary)
    cfg["cave"]["dem"].update(settle_s=20.0)
    cfg["cave"]["draw"]["warm_up_columns"] = 0.0  # these tests check the draw itself, not a mature cave
    cfg["mine"]["report_months"] = [0.5, 1.0]
    return cfg


def setup_of(cfg: dict) -> CaveSetup:
    return CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
