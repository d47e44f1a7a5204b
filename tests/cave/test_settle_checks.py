"""The rest checks of the settle (``cavefrag.cave.runs``) on settle-log rows: what passes, what fails
and that the message names the number and its limit; the deck's extension test reads the same row."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cavefrag.cave.deck import KE_TOLERANCE, SETTLE_EXTENSIONS, SETTLE_FILES, TEMPLATE, deck_values
from cavefrag.cave.keys import settle_params
from cavefrag.cave.runs import SettleError, check_settled, settle_state
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config
from cavefrag.liggghts.decks import render_template

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def setup() -> CaveSetup:
    return CaveSetup.from_config(settle_params(load_config(REPO / "config" / "ci.yaml")))


def rows(setup: CaveSetup, last_ke_ratio: float) -> np.ndarray:
    """Settle-log rows (step, KE, weight, base F_z, wall F_z) of a column whose base carries its weight."""
    weight = 1.0e9
    steps = np.arange(0, 4000, 100.0)
    ke = np.full(steps.size, 1.0)
    ke[-1] = last_ke_ratio * weight * setup.geometry.top_m
    ones = np.ones(steps.size)
    return np.column_stack([steps, ke, weight * ones, -weight * ones, 0.0 * ones])


def test_a_column_at_the_limit_passes_and_just_above_it_fails_naming_the_number(setup):
    check_settled(settle_state(rows(setup, KE_TOLERANCE), setup))
    with pytest.raises(SettleError, match=r"kinetic energy 2e-06 × m g H \(limit 1e-06\)"):
        check_settled(settle_state(rows(setup, 2.0 * KE_TOLERANCE), setup))


def test_a_base_force_that_does_not_carry_the_weight_fails(setup):
    bad = rows(setup, 0.0)
    bad[:, 3] *= 0.9
    with pytest.raises(SettleError, match="base \\+ walls carry"):
        check_settled(settle_state(bad, setup))


def test_the_deck_extends_the_settle_on_the_row_the_check_reads(setup):
    deck = render_template(TEMPLATE, "settle", deck_values(setup, SETTLE_FILES))
    assert f"variable extension loop {SETTLE_EXTENSIONS}" in deck
    top = f"{setup.geometry.top_m!r}"
    assert f'if "$(f_settle_log[1]/(f_settle_log[2]*{top})) <= {KE_TOLERANCE!r}"' in deck
    assert "v_ke v_weight" in deck  # f_settle_log[1] and [2]: the KE and weight columns settle_state reads
