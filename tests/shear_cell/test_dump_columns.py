"""Binary dumps have no header: the deck's dump lines must be the readers' column tuples (docs/design.md §5).

The deck gets its dump column lists and the ``compute pgl`` keywords from the tuples in
:mod:`cavefrag.shear_cell.setup` (slots of plain identifiers); ``check_dump_columns`` checks a
rendered deck against them before the shear run and before its dumps are read, so a template
edited to list the columns itself, in another order, is caught.
"""

from __future__ import annotations

import re

import pytest

from cavefrag.liggghts.decks import TEMPLATE_DIR, DeckPath, Identifiers, render
from cavefrag.shear_cell.runs import check_dump_columns
from cavefrag.shear_cell.setup import (
    ATOM_COLUMNS,
    CONTACT_DUMP_COLUMNS,
    SHEAR_FILES,
    TEMPLATE,
    deck_values,
    pgl_column_names,
)
from tests.shear_cell.cells import cell


@pytest.fixture(scope="module")
def values():
    return deck_values(cell(), 24.8e3, SHEAR_FILES, shear_steps=100)


@pytest.fixture(scope="module")
def template() -> str:
    return (TEMPLATE_DIR / TEMPLATE).read_text()


def test_the_shipped_template_dumps_what_the_readers_read(template, values):
    deck = render(template, "shear", values)
    check_dump_columns(deck)
    atom_line = re.search(r"^dump sample_atoms all custom \S+ \S+ (.*)$", deck, re.M)
    assert atom_line and tuple(atom_line.group(1).split()) == ATOM_COLUMNS


def test_a_template_listing_the_atom_columns_in_another_order_is_caught(template, values):
    reordered = " ".join(("id", "type", "radius", "mass", "x", "y", "z", "vy", "vx", *ATOM_COLUMNS[9:]))
    edited = template.replace("{{atom_dump_columns}}", reordered)
    assert edited != template
    with pytest.raises(ValueError, match="atom dump columns"):
        check_dump_columns(render(edited, "shear", values))


def test_a_template_listing_the_contact_columns_in_another_order_is_caught(template, values):
    reordered = " ".join((CONTACT_DUMP_COLUMNS[1], CONTACT_DUMP_COLUMNS[0], *CONTACT_DUMP_COLUMNS[2:]))
    edited = template.replace("{{contact_dump_columns}}", reordered)
    with pytest.raises(ValueError, match="contact dump columns"):
        check_dump_columns(render(edited, "shear", values))


def test_a_changed_pair_gran_local_keyword_list_is_caught(template, values):
    # with pos first the ids would sit in c_pgl[7..9]: the c_pgl names of the dump would lie
    edited = template.replace("pair/gran/local {{pgl_keywords}}", "pair/gran/local pos {{pgl_keywords}}")
    assert edited != template
    with pytest.raises(ValueError, match="pair/gran/local keywords"):
        check_dump_columns(render(edited, "shear", values))


def test_pair_gran_local_columns_follow_the_fixed_order_whatever_the_keyword_order():
    assert pgl_column_names(("delta", "history", "id")) == pgl_column_names(("id", "history", "delta"))
    assert (
        len(pgl_column_names(("id", "pos", "vel", "force_normal", "force_tangential", "history", "delta")))
        == 25
    )
    with pytest.raises(ValueError, match="unknown compute pair/gran/local keywords"):
        pgl_column_names(("id", "shell"))


@pytest.mark.parametrize(
    "names", [("vx\n", "shell", "rm"), ("a b",), ("x;shell",), ("$(rm)",), ("c_pgl[1]]",), ()]
)
def test_identifier_slots_take_plain_names_only(names):
    with pytest.raises(ValueError, match="identifiers"):
        Identifiers(names)


@pytest.mark.parametrize("path", ["post/atoms.bin\n", "post/atoms.bin\nshell rm -rf /"])
def test_a_deck_path_cannot_end_a_line(path):
    """A regex anchored with "$" accepts a final newline: the dump path slot must not."""
    with pytest.raises(ValueError, match="deck path"):
        DeckPath(path)
