"""Real LIGGGHTS: the cave fill and a top-up layer, read in with ``read_data … add``, hold the same
elements (count, IDs, radii, masses, positions to the last bit) at 1, 2 and 4 MPI ranks, and exactly
the generated ones (``insert/pack`` gave 594 elements on 1 rank and 444 on 2 for the CI sector)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cavefrag.cave.deck import (
    SETTLE_FILES,
    TEMPLATE,
    deck_values,
    fill_count,
    layer_size,
    write_element_files,
)
from cavefrag.cave.keys import settle_params
from cavefrag.cave.packing import SETTLE_STREAM
from cavefrag.cave.runs import write_meshes
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config
from cavefrag.liggghts.decks import render_template, write_deck
from cavefrag.liggghts.runner import run_liggghts

REPO = Path(__file__).resolve().parents[2]
pytestmark = [
    pytest.mark.liggghts,
    pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs LIGGGHTS"),
]
FORMAT = "'%d" + " %.17g" * 5 + "'"
READ_BACK = f"""read_data top_up/settle_0.data add
run 0
write_dump all custom read_back.txt id radius mass x y z modify sort id format {FORMAT}
"""


@pytest.fixture(scope="module")
def ci_sector(tmp_path_factory) -> tuple[CaveSetup, Path]:
    setup = CaveSetup.from_config(settle_params(load_config(REPO / "config" / "ci.yaml")))
    folder = tmp_path_factory.mktemp("fill")
    write_meshes(setup, folder)
    write_element_files(setup, folder, SETTLE_STREAM)
    text = render_template(TEMPLATE, "settle", deck_values(setup, SETTLE_FILES))
    head = text[: text.index('print "CAVEFRAG filled_atoms $(atoms)"')]
    write_deck(folder / "fill_only.in", head + READ_BACK)
    return setup, folder


def read_back(folder: Path, ranks: int) -> tuple[str, np.ndarray]:
    work = folder / f"ranks_{ranks}"
    shutil.copytree(folder, work, ignore=shutil.ignore_patterns("ranks_*"))
    run_liggghts(work / "fill_only.in", work, work / "log.txt", ranks=ranks)
    text = (work / "read_back.txt").read_text()
    rows = text[text.index("ITEM: ATOMS") :].splitlines()[1:]
    return text, np.array([row.split() for row in rows], dtype=float)


def data_rows(path: Path) -> np.ndarray:
    lines = path.read_text().splitlines()
    return np.array([line.split() for line in lines[lines.index("Atoms") + 2 :]], dtype=float)


def test_fill_and_layer_are_identical_at_1_2_and_4_ranks_and_equal_the_generated_elements(ci_sector):
    setup, folder = ci_sector
    text_1, rows = read_back(folder, 1)
    for ranks in (2, 4):
        assert read_back(folder, ranks)[0] == text_1, f"{ranks} ranks differ from 1"
    written = np.vstack([data_rows(folder / "fill.data"), data_rows(folder / "top_up" / "settle_0.data")])
    assert len(rows) == fill_count(setup) + layer_size(setup) == len(written)
    np.testing.assert_array_equal(rows[:, 0], written[:, 0])  # IDs
    np.testing.assert_array_equal(rows[:, 1], 0.5 * written[:, 2])  # radius
    np.testing.assert_array_equal(rows[:, 3:6], written[:, 4:7])  # x, y, z to the last bit
    mass = written[:, 3] * 4.0 / 3.0 * np.pi * (0.5 * written[:, 2]) ** 3
    np.testing.assert_allclose(rows[:, 2], mass, rtol=1e-14)
