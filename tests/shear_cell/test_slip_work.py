"""The Coulomb-limit slip-power estimator on hand-made contacts (no LIGGGHTS needed)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cavefrag.config import load_config
from cavefrag.liggghts.dumps import DumpFrame
from cavefrag.shear_cell.setup import ATOM_COLUMNS, CONTACT_COLUMNS, ShearCellSetup
from cavefrag.shear_cell.slipwork import slip_sample

REPO = Path(__file__).resolve().parents[2]
R = 5e-4
BOX = np.array([[0.0, 0.008], [0.0, 0.006], [0.0, 0.02]])


@pytest.fixture(scope="module")
def setup() -> ShearCellSetup:
    cfg = load_config(REPO / "config" / "ci.yaml")
    return dataclasses.replace(
        ShearCellSetup.from_config({"shear_cell": cfg["shear_cell"], "numerics": cfg["numerics"]}),
        friction=0.5,
    )


def atoms(rows):
    return DumpFrame(10, BOX, ATOM_COLUMNS, np.array(rows, dtype=float))


def atom(ident, kind, x, v=(0, 0, 0), w=(0, 0, 0), y=0.003, z=0.005):
    return [ident, kind, R, 1e-6, x, y, z, *v, *w]


def contacts(rows):
    return DumpFrame(10, BOX, CONTACT_COLUMNS, np.array(rows, dtype=float).reshape(-1, len(CONTACT_COLUMNS)))


def contact(i, j, fn, history, delta=1e-5):
    return [i, j, fn, 0, 0, 0, 0, 0, history, 0, 0, delta]


def test_sliding_contact_across_the_periodic_boundary_includes_rotation(setup):
    # particle 1 near x = 0, particle 2 near x = L: they touch through the periodic x boundary
    gap = 2 * R - 1e-5
    frame = atoms([atom(1, 1, 0.0002, v=(0, 0, 0.3)), atom(2, 1, 0.008 + 0.0002 - gap, w=(0.0, 100.0, 0.0))])
    fn = 0.01
    sliding_history = 1.01 * setup.friction * fn / setup.kt_n_per_m
    sample = slip_sample(frame, contacts([contact(1, 2, fn, sliding_history)]), setup)
    # branch 2 -> 1 is +x (minimum image); v_rel = v1 - v2 - (R2 ω2) × n with n = +x
    arm = R - 0.5e-5
    v_rel = np.array([0, 0, 0.3]) - np.cross(arm * np.array([0, 100.0, 0]), [1.0, 0, 0])
    assert sample.sliding.tolist() == [True]
    assert sample.power_w[0] == pytest.approx(setup.friction * fn * np.linalg.norm(v_rel[1:]), rel=1e-9)


def test_sticking_contact_does_no_slip_work(setup):
    frame = atoms([atom(1, 1, 0.002, v=(0, 0, 0.3)), atom(2, 1, 0.002 + 2 * R - 1e-5)])
    fn = 0.01
    sample = slip_sample(
        frame, contacts([contact(1, 2, fn, 0.5 * setup.friction * fn / setup.kt_n_per_m)]), setup
    )
    assert sample.sliding.tolist() == [False]
    assert sample.power_w.tolist() == [0.0]
    assert sample.damping_power_w[0] > 0.0  # a sticking contact with relative motion is damped


def test_plate_plate_pairs_are_dropped_and_unknown_atoms_refused(setup):
    frame = atoms([atom(1, 2, 0.001), atom(2, 2, 0.002), atom(3, 1, 0.003)])
    sample = slip_sample(frame, contacts([contact(1, 2, 0.01, 1.0), contact(2, 3, 0.01, 1.0)]), setup)
    assert sample.i.size == 1
    with pytest.raises(ValueError, match="missing from the atom dump"):
        slip_sample(frame, contacts([contact(1, 9, 0.01, 1.0)]), setup)
