"""The streaming shear-run reader against the list-based reader it replaced (docs/design.md §12), bit for bit.

A tiny real shear run of the CI cell is read by :func:`read_shear_run` (one atom and one contact frame
in memory at a time) and by a frozen copy of the old path below (every frame of both dumps read into
lists, then dicts of all frames); every array of the two histories must be equal to the last bit, also
when frames or stress rows are missing, and the checks must raise the same errors.

The frozen copy repeats the reduction of :func:`cavefrag.shear_cell.history.shear_history` (the
per-sample slip work, the stresses, strain and energies) on purpose, and the ``duplicates`` command
pairs the two: it is the independent reference the package is checked against, so it must not call
the package's reduction and must not follow the package when that changes.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from cavefrag.core.constants import STANDARD_GRAVITY_M_S2
from cavefrag.liggghts.ave_time import read_ave_time
from cavefrag.liggghts.dumps import DumpFrame, read_binary_dump, read_text_dump
from cavefrag.shear_cell.history import ShearHistory, shear_history
from cavefrag.shear_cell.runs import read_shear_frames, read_shear_run, run_compaction, run_shear
from cavefrag.shear_cell.setup import (
    ATOM_COLUMNS,
    CONTACT_COLUMNS,
    CONTACT_DUMP_COLUMNS,
    SAMPLE_TYPE,
    SHEAR_FILES,
    ShearCellSetup,
)
from cavefrag.shear_cell.slipwork import slip_sample
from tests.shear_cell.cells import cell

SIGMA_N_PA = 24.8e3

# ------------------------------------------------------------- the old list-based path (frozen copy)


def _old_labelled_contacts(frames: list[DumpFrame]) -> list[DumpFrame]:
    out = []
    for frame in frames:
        if frame.columns != CONTACT_DUMP_COLUMNS:
            raise ValueError(
                f"contact dump at step {frame.step}: columns {frame.columns} "
                f"differ from {CONTACT_DUMP_COLUMNS}"
            )
        out.append(DumpFrame(frame.step, frame.box_m, CONTACT_COLUMNS, frame.data, frame.tilt))
    return out


def _old_sorted_by_id(frame: DumpFrame) -> DumpFrame:
    order = np.argsort(frame.column("id"), kind="stable")
    return DumpFrame(frame.step, frame.box_m, frame.columns, frame.data[order])


def _old_shear_history(
    atom_frames: list[DumpFrame],
    contact_frames: list[DumpFrame],
    stress_rows: NDArray[np.float64],
    energy_rows: NDArray[np.float64],
    setup: ShearCellSetup,
    start_step: int,
) -> ShearHistory:
    atoms_by_step = {f.step: _old_sorted_by_id(f) for f in atom_frames}
    stress_by_step = {int(r[0]): r for r in stress_rows}
    energy_by_step = {int(r[0]): r for r in energy_rows}
    steps = sorted(
        f.step
        for f in contact_frames
        if f.step > start_step and f.step in atoms_by_step and f.step in stress_by_step
    )
    if len(steps) < 3:
        raise ValueError(f"need at least 3 common samples of atoms, contacts and stresses, got {len(steps)}")
    contacts_by_step = {f.step: f for f in contact_frames}
    first = atoms_by_step[steps[0]]
    sample_rows = first.column("type").astype(int) == SAMPLE_TYPE
    particle_id = first.column("id").astype(np.int64)[sample_rows]
    step_arr = np.asarray(steps, dtype=np.int64)
    interval_s = np.diff(np.concatenate([[start_step], step_arr])) * setup.timestep_s
    area = setup.length_x_m * setup.length_y_m
    n_s, n_p = len(steps), particle_id.size
    slip_work = np.zeros((n_s, n_p))
    slip_total, damping, elastic, kinetic = (np.zeros(n_s) for _ in range(4))
    for k, step in enumerate(steps):
        atoms = atoms_by_step[step]
        if not np.array_equal(atoms.column("id").astype(np.int64)[sample_rows], particle_id):
            raise ValueError(f"atom dump at step {step}: particles changed (dump_modify sort id expected)")
        sample = slip_sample(atoms, contacts_by_step[step], setup)
        per_atom = np.zeros(atoms.n_rows)
        half = 0.5 * sample.power_w * interval_s[k]
        np.add.at(per_atom, sample.i, half)
        np.add.at(per_atom, sample.j, half)
        slip_work[k] = per_atom[sample_rows]
        slip_total[k] = sample.power_w.sum() * interval_s[k]
        damping[k] = sample.damping_power_w.sum() * interval_s[k]
        elastic[k] = sample.elastic_energy_j.sum()
        kinetic[k] = energy_by_step[step][1:3].sum() if step in energy_by_step else np.nan
    stress = np.array([stress_by_step[s] for s in steps])
    travel = setup.plate_speed_m_s * setup.timestep_s * (step_arr - start_step)
    strain_increment = np.diff(np.concatenate([[0.0], travel])) / stress[:, 3]
    z_first = first.column("z")[sample_rows]
    last = atoms_by_step[steps[-1]]
    z_last = last.column("z")[sample_rows]
    masses = first.column("mass")[sample_rows]
    return ShearHistory(
        step=step_arr,
        time_s=(step_arr - start_step) * setup.timestep_s,
        strain=np.cumsum(strain_increment),
        sigma_n_pa=stress[:, 1],
        tau_pa=stress[:, 2],
        gap_m=stress[:, 3],
        particle_id=particle_id,
        radius_m=first.column("radius")[sample_rows],
        mass_kg=masses,
        slip_work_j=slip_work,
        slip_total_j=slip_total,
        damping_j=damping,
        elastic_j=elastic,
        kinetic_j=kinetic,
        plate_work_j=-stress[:, 2] * area * setup.plate_speed_m_s * interval_s,
        plate_normal_work_j=-stress[:, 1] * area * stress[:, 4] * interval_s,
        gravity_work_j=float(np.sum(masses * STANDARD_GRAVITY_M_S2 * (z_first - z_last))),
    )


def _old_frames(workdir: Path) -> tuple[list[DumpFrame], list[DumpFrame]]:
    atoms = read_binary_dump(workdir / SHEAR_FILES["atoms_dump"], ATOM_COLUMNS)
    return atoms, _old_labelled_contacts(read_text_dump(workdir / SHEAR_FILES["contacts_dump"]))


def _logs(workdir: Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return read_ave_time(workdir / SHEAR_FILES["stress_file"]), read_ave_time(
        workdir / SHEAR_FILES["energy_file"]
    )


def old_read_shear_run(setup: ShearCellSetup, workdir: Path, start_step: int) -> ShearHistory:
    """``read_shear_run`` as it was: every frame of both dumps in lists, then dicts of all frames."""
    atoms, contacts = _old_frames(workdir)
    return _old_shear_history(atoms, contacts, *_logs(workdir), setup, start_step)


# ------------------------------------------------------------------------------------------ helpers


def assert_same_history(new: ShearHistory, old: ShearHistory) -> None:
    """Every array of ``new`` equal to ``old``'s to the last bit (NaN where ``old`` has NaN)."""
    for field in dataclasses.fields(ShearHistory):
        a, b = getattr(new, field.name), getattr(old, field.name)
        if field.name == "gravity_work_j":
            assert a == b
            continue
        assert a.dtype == b.dtype, field.name
        assert a.shape == b.shape, field.name
        np.testing.assert_array_equal(a, b, err_msg=field.name, strict=True)
        assert a.tobytes() == b.tobytes(), field.name  # bit for bit, NaN payloads too


def _with_start_frames(
    atoms: list[DumpFrame], contacts: list[DumpFrame], start: int
) -> tuple[list[DumpFrame], list[DumpFrame]]:
    """The frames with a copy of the first ones at the start step in front (the restart's step is no
    dump step of the deck; a frame there must not become a sample)."""
    assert atoms[0].step > start and contacts[0].step > start
    at_start = [dataclasses.replace(frames[0], step=start) for frames in (atoms, contacts)]
    return [at_start[0], *atoms], [at_start[1], *contacts]


@pytest.fixture(scope="module")
def shear_run(tmp_path_factory):
    """A short real shear run of the CI cell (~40 samples of 300 particles): setup, workdir, start."""
    setup = cell(strain_target=0.5)
    workdir = tmp_path_factory.mktemp("streaming_reader")
    compact = run_compaction(setup, SIGMA_N_PA, workdir, workdir / "compact.log")
    run_shear(setup, SIGMA_N_PA, compact["gap_m"], workdir, workdir / "shear.log")
    return setup, workdir, compact["restart_step"]


# -------------------------------------------------------------------------------------------- tests


@pytest.mark.liggghts
def test_streaming_read_shear_run_is_bit_identical_to_the_list_reader(shear_run):
    setup, workdir, start = shear_run
    new = read_shear_run(setup, workdir, start)
    old = old_read_shear_run(setup, workdir, start)
    assert new.step.size >= 30 and new.step[0] > start
    assert_same_history(new, old)


@pytest.mark.liggghts
def test_read_shear_frames_gives_the_list_readers_frames(shear_run):
    _, workdir, _ = shear_run
    atoms, contacts = read_shear_frames(workdir)
    old_atoms, old_contacts = _old_frames(workdir)
    for new_frames, old_frames in ((atoms, old_atoms), (contacts, old_contacts)):
        n = 0
        for new_frame, old_frame in zip(new_frames, old_frames, strict=True):
            assert (new_frame.step, new_frame.columns) == (old_frame.step, old_frame.columns)
            np.testing.assert_array_equal(new_frame.box_m, old_frame.box_m, strict=True)
            np.testing.assert_array_equal(new_frame.data, old_frame.data, strict=True)
            n += 1
        assert n == len(old_frames) > 30


@pytest.mark.liggghts
def test_missing_frames_and_rows_are_skipped_as_before(shear_run):
    """Only steps present in atoms, contacts and stress rows are samples; a missing energy row gives
    a NaN kinetic energy: the same steps and arrays as the list reader, whichever frame is missing."""
    setup, workdir, start = shear_run
    atoms, contacts = _with_start_frames(*_old_frames(workdir), start)
    stress, energy = _logs(workdir)
    stress = np.vstack([stress[:1], stress])
    stress[0, 0] = start
    steps = [f.step for f in atoms]
    assert steps == [f.step for f in contacts] and steps[0] == start
    cases = {
        "atom frame": ({steps[3]}, set(), set(), set()),
        "contact frame": (set(), {steps[5]}, set(), set()),
        "stress row": (set(), set(), {steps[7]}, set()),
        "energy row": (set(), set(), set(), {steps[9]}),
        "first and last": ({steps[1]}, {steps[-1]}, set(), set()),
        "several": ({steps[2], steps[11]}, {steps[4], steps[11]}, {steps[6], steps[13]}, {steps[8]}),
    }
    for name, (no_atoms, no_contacts, no_stress, no_energy) in cases.items():
        args = (
            [f for f in atoms if f.step not in no_atoms],
            [f for f in contacts if f.step not in no_contacts],
            stress[~np.isin(stress[:, 0], list(no_stress))],
            energy[~np.isin(energy[:, 0], list(no_energy))],
        )
        old = _old_shear_history(*args, setup, start)
        new = shear_history(iter(args[0]), iter(args[1]), *args[2:], setup, start)
        assert_same_history(new, old)
        dropped = no_atoms | no_contacts | no_stress
        assert not set(new.step.tolist()) & dropped, name
        assert new.step.size == len(steps) - 1 - len(dropped), name
        if no_energy:
            assert np.isnan(new.kinetic_j).sum() == len(no_energy), name


def _message(call) -> str:
    with pytest.raises(ValueError) as info:
        call()
    return str(info.value)


@pytest.mark.liggghts
def test_the_checks_raise_as_before(shear_run):
    setup, workdir, start = shear_run
    atoms, contacts = _old_frames(workdir)
    stress, energy = _logs(workdir)

    def both(atom_frames, contact_frames, stress_rows=stress, start_step=start):
        old = _message(
            lambda: _old_shear_history(atom_frames, contact_frames, stress_rows, energy, setup, start_step)
        )
        new = _message(
            lambda: shear_history(
                iter(atom_frames), iter(contact_frames), stress_rows, energy, setup, start_step
            )
        )
        assert new == old
        return new

    # fewer than 3 common samples: too few frames, or all samples at or before the start step
    assert "got 2" in both(atoms[:2], contacts[:2])
    assert "got 2" in both(*_with_start_frames(atoms[:2], contacts[:2], start))
    assert "got 0" in both(atoms, contacts, start_step=atoms[-1].step)
    assert "got 1" in both(atoms, contacts, stress_rows=stress[-1:])
    # a sample particle relabelled between samples
    swapped = atoms[6].data.copy()
    ids = swapped[:, ATOM_COLUMNS.index("id")]
    sample = np.flatnonzero(swapped[:, ATOM_COLUMNS.index("type")] == SAMPLE_TYPE)
    ids[sample[0]] = ids.max() + 1
    changed = [*atoms[:6], dataclasses.replace(atoms[6], data=swapped), *atoms[7:]]
    assert f"atom dump at step {atoms[6].step}: particles changed" in both(changed, contacts)


@pytest.mark.liggghts
def test_contact_columns_are_checked_while_streaming(shear_run, tmp_path):
    _, workdir, _ = shear_run
    text = (workdir / SHEAR_FILES["contacts_dump"]).read_bytes()
    cut = text.find(b"ITEM: TIMESTEP", len(text) // 2)
    bad = text[:cut] + text[cut:].replace(b"c_pgl[7]", b"c_pgl[8]", 1)
    (tmp_path / "post").mkdir()
    for name in ("atoms_dump", "stress_file", "energy_file"):
        (tmp_path / SHEAR_FILES[name]).write_bytes((workdir / SHEAR_FILES[name]).read_bytes())
    (tmp_path / "shear.in").write_bytes((workdir / "shear.in").read_bytes())
    (tmp_path / SHEAR_FILES["contacts_dump"]).write_bytes(bad)
    with pytest.raises(ValueError, match=r"contact dump at step \d+: columns .* differ from"):
        _old_labelled_contacts(read_text_dump(tmp_path / SHEAR_FILES["contacts_dump"]))
    _, contacts = read_shear_frames(tmp_path)
    first = next(contacts)  # lazy: the bad frame lies in the second half
    assert first.columns == CONTACT_COLUMNS
    with pytest.raises(ValueError, match=r"contact dump at step \d+: columns .* differ from"):
        list(contacts)


def _frame(step: int, ids: list[int]) -> DumpFrame:
    return DumpFrame(step, np.zeros((3, 2)), ("id",), np.array(ids, dtype=float)[:, None])


def test_frames_out_of_step_order_are_refused():
    """The streams are consumed in step order; a frame that goes back in step is an error."""
    setup = cell(strain_target=0.5)
    stress = np.array([[40, 1.0, 1.0, 1.0, 0.0]])  # frames before step 40 are no samples: never read
    frames = [_frame(s, [1]) for s in (10, 30, 20, 40)]
    with pytest.raises(ValueError, match=r"atom dump: step 20 after step 30"):
        shear_history(iter(frames), iter(frames), stress, stress, setup, 0)
    ordered = [_frame(s, [1]) for s in (10, 20, 30, 40)]
    with pytest.raises(ValueError, match=r"contact dump: step 30 after step 30"):
        shear_history(iter(ordered), iter([*ordered[:3], ordered[2]]), stress, stress, setup, 0)
