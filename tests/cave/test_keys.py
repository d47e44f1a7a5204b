"""The cave DEM keys: a run at another rank count or with another deck is never reused, moving an
import of a deck module keeps the key, and the order a config writes its keys in does not matter."""

from __future__ import annotations

import copy
from pathlib import Path

from cavefrag.cave import keys as cave_keys
from cavefrag.cave.isolated_draw import isolated_draw_params
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.config import load_config

REPO = Path(__file__).resolve().parents[2]


def test_the_dem_keys_hold_the_rank_count_and_the_deck_text(tmp_path, monkeypatch):
    """A run at one rank count is never reused for another (the trajectories differ in their last
    digits), and a change of the deck or of what writes its element files re-runs the DEM."""
    cfg = load_config(REPO / "config" / "ci.yaml")
    settle, draw = (
        cave_keys.CaveDemKeys.from_config(cfg).settle_hash,
        cave_keys.CaveDemKeys.from_config(cfg).draw_hash,
    )
    other = copy.deepcopy(cfg)
    other["cave"]["dem"]["ranks"] = 3
    assert cave_keys.CaveDemKeys.from_config(other).settle_hash != settle
    assert cave_keys.CaveDemKeys.from_config(other).draw_hash != draw
    assert cave_keys.CaveDemKeys.from_config(copy.deepcopy(cfg)).settle_hash == settle
    edited = tmp_path / "cave_sector.in"
    edited.write_text(cave_keys.DECK_SOURCES[0].read_text() + "# an edit\n")
    monkeypatch.setattr(cave_keys, "DECK_SOURCES", (edited, *cave_keys.DECK_SOURCES[1:]))
    assert cave_keys.CaveDemKeys.from_config(cfg).settle_hash != settle


def test_deck_key_ignores_imports_docstrings_and_comments(tmp_path, monkeypatch):
    """Moving an import (a layout change), rewording a docstring or a comment keeps the DEM key; a change
    of the code that writes the deck re-keys it."""
    deck_py = next(p for p in cave_keys.DECK_SOURCES if p.name == "deck.py")
    index = cave_keys.DECK_SOURCES.index(deck_py)
    before = cave_keys.deck_fingerprint()
    text = deck_py.read_text()
    first_import = next(
        line for line in text.splitlines() if line.startswith("from cavefrag.") and not line.endswith("(")
    )

    def fingerprint_with(edited_text):
        edited = tmp_path / "deck.py"
        edited.write_text(edited_text)
        sources = list(cave_keys.DECK_SOURCES)
        sources[index] = edited
        monkeypatch.setattr(cave_keys, "DECK_SOURCES", tuple(sources))
        return cave_keys.deck_fingerprint()

    moved = text.replace(first_import + "\n", "").replace(
        "from __future__ import annotations\n", "from __future__ import annotations\n\n" + first_import + "\n"
    )
    assert moved != text and fingerprint_with(moved) == before
    multi_line = text.replace(first_import, first_import.replace(" import ", " import (\n    ") + ",\n)")
    assert fingerprint_with(multi_line) == before
    assert fingerprint_with(text.replace('"""', '"""Reworded. ', 1)) == before  # the module docstring
    assert fingerprint_with(text + "\n# a comment\n\n") == before
    assert fingerprint_with(text + "\nEXTRA_SLOT = 1\n") != before
    assert fingerprint_with(text.replace("    return values\n", "    return dict(values)\n")) != before


def test_cave_dem_params_do_not_depend_on_the_order_the_config_wrote_its_keys_in():
    """Snakemake compares params with their order: the same values written in another order (a mine that
    lists cave.draw's keys differently) must give the same params, or a shared DEM run would re-run."""
    cfg = load_config(REPO / "config" / "ci.yaml")
    reordered = copy.deepcopy(cfg)
    for section in ("sector", "dem", "draw"):
        reordered["cave"][section] = dict(reversed(list(cfg["cave"][section].items())))
    assert list(reordered["cave"]["draw"]) != list(cfg["cave"]["draw"])
    for params in (settle_params, draw_params, isolated_draw_params):
        assert repr(params(reordered)) == repr(params(cfg)), params.__name__
