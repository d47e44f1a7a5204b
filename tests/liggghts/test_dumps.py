"""Dump readers (cavefrag.liggghts.dumps) against real LIGGGHTS 3.8 output and small synthetic files.

The LIGGGHTS tests run tests/liggghts/data/liggghts/in.dumps once per module on 1 MPI rank and once on 2
ranks (about a second each; tests/liggghts/dump_samples.py): ~600 spheres fall onto a frozen layer, the
top of the column is deleted between two runs, and the same atoms are dumped as full-precision text,
default-format text, binary, per-rank (``%``) and per-step (``*``) files, plus a ``dump local`` of
``compute pair/gran/local``.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from cavefrag.liggghts.dumps import (
    DumpFrame,
    dump_files,
    frames_by_step,
    read_binary_dump,
    read_dump,
    read_text_dump,
)
from tests.liggghts.dump_samples import ATOM_COLUMNS, binary_frame, frame_offsets, run_dumps_deck

PGL_COLUMNS = tuple(f"c_pgl[{i}]" for i in range(1, 26))
# compute pair/gran/local id pos vel force_normal force_tangential history delta, output order:
# pos 1-6, vel 7-12, id 13-15 (id1 id2 periodic flag), force_normal 16-18, force_tangential 19-21,
# history 22-24, delta 25
PGL_ID1, PGL_ID2, PGL_PERIODIC = "c_pgl[13]", "c_pgl[14]", "c_pgl[15]"
PGL_POS1 = ("c_pgl[1]", "c_pgl[2]", "c_pgl[3]")
PGL_FN = ("c_pgl[16]", "c_pgl[17]", "c_pgl[18]")
PGL_DELTA = "c_pgl[25]"
FRAME3_STEP = 200  # dump every 50 steps from step 50


@pytest.fixture(scope="module", params=[1, 2], ids=["1rank", "2ranks"])
def run(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int]:
    """Directory ``post`` with the dumps of one LIGGGHTS run of in.dumps, and the number of MPI ranks."""
    nprocs = request.param
    return run_dumps_deck(nprocs, tmp_path_factory.mktemp(f"liggghts_{nprocs}rank")), nprocs


def _atom_counts(post: Path) -> dict[int, int]:
    """Atom count per dump step, written by the deck's fix print (step, atoms)."""
    table = np.loadtxt(post / "natoms.txt", dtype=np.int64, ndmin=2)
    return {int(step): int(n) for step, n in table}


def _sorted_by_id(frame: DumpFrame) -> np.ndarray:
    return frame.data[np.argsort(frame.column("id"), kind="stable")]


def _assert_same_frames(a: list[DumpFrame], b: list[DumpFrame]) -> None:
    assert [f.step for f in a] == [f.step for f in b]
    for fa, fb in zip(a, b, strict=True):
        assert fa.columns == fb.columns
        np.testing.assert_array_equal(fa.box_m, fb.box_m)
        np.testing.assert_array_equal(fa.data, fb.data)


def _binary_headers(path: Path) -> list[tuple[int, int, int, list[int]]]:
    """(step, natoms, size_one, chunk sizes) per frame, walking the documented binary layout."""
    content, pos, out = path.read_bytes(), 0, []
    while pos < len(content):
        step, natoms, triclinic = struct.unpack_from("<qqi", content, pos)
        pos += 20 + 24 + 48 + (24 if triclinic else 0)
        size_one, nchunk = struct.unpack_from("<ii", content, pos)
        pos += 8
        sizes = []
        for _ in range(nchunk):
            (n,) = struct.unpack_from("<i", content, pos)
            sizes.append(n)
            pos += 4 + 8 * n
        out.append((step, natoms, size_one, sizes))
    assert pos == len(content)
    return out


# ------------------------------------------------------------------------------------- real LIGGGHTS


@pytest.mark.liggghts
def test_text_and_binary_dumps_agree(run: tuple[Path, int]) -> None:
    post, _ = run
    text = read_text_dump(post / "atoms.txt")
    binary = read_binary_dump(post / "atoms.bin", ATOM_COLUMNS)
    assert len(text) == len(binary) == 7
    for ft, fb in zip(text, binary, strict=True):
        assert ft.step == fb.step
        assert ft.columns == fb.columns == ATOM_COLUMNS
        np.testing.assert_array_equal(ft.box_m, [[0.0, 0.008], [0.0, 0.008], [0.0, 0.016]])
        np.testing.assert_array_equal(ft.box_m, fb.box_m)
        # %.17g text round-trips doubles exactly
        np.testing.assert_array_equal(_sorted_by_id(ft), _sorted_by_id(fb))
    _assert_same_frames(read_dump(post / "atoms.txt"), read_dump(post / "atoms.bin", ATOM_COLUMNS))
    # the default %g text format keeps 6 significant digits
    for fg, fb in zip(
        read_dump(post / "atoms_g.txt"), read_dump(post / "atoms.bin", ATOM_COLUMNS), strict=True
    ):
        np.testing.assert_allclose(fg.data, fb.data, rtol=1e-5, atol=0.0)


@pytest.mark.liggghts
def test_binary_layout_has_one_chunk_per_rank(run: tuple[Path, int]) -> None:
    post, nprocs = run
    single = _binary_headers(post / "atoms.bin")
    per_rank = [_binary_headers(post / f"atoms_{rank}.bin") for rank in range(nprocs)]
    for k, (step, natoms, size_one, sizes) in enumerate(single):
        assert size_one == len(ATOM_COLUMNS)
        assert len(sizes) == nprocs
        assert sum(sizes) == natoms * size_one
        # a per-rank file has one chunk; its natoms counts that rank's atoms only
        assert [h[k][0] for h in per_rank] == [step] * nprocs
        assert [len(h[k][3]) for h in per_rank] == [1] * nprocs
        assert sum(h[k][1] for h in per_rank) == natoms
    assert not (post / f"atoms_{nprocs}.bin").exists()


@pytest.mark.liggghts
def test_changing_atom_count(run: tuple[Path, int]) -> None:
    post, _ = run
    counts = _atom_counts(post)
    steps = list(range(50, 351, 50))
    assert list(counts) == steps
    assert counts[200] > counts[250]  # delete_atoms between the runs
    per_step = dump_files(post / "step_*.bin")
    assert [p.name for p in per_step] == [f"step_{s}.bin" for s in steps]  # numeric, not lexical
    sources = {
        "text": read_dump(post / "atoms.txt"),
        "binary": read_dump(post / "atoms.bin", ATOM_COLUMNS),
        "per-step binary": read_dump(per_step, ATOM_COLUMNS),
        "raw text": read_text_dump(post / "atoms_g.txt"),
    }
    for name, frames in sources.items():
        assert {f.step: f.n_rows for f in frames} == counts, name
    by_step = frames_by_step(sources["text"])
    assert list(by_step) == steps
    kept = by_step[250].column("id")
    assert np.isin(kept, by_step[200].column("id")).all()


@pytest.mark.liggghts
def test_dump_local_rows_are_the_contacts(run: tuple[Path, int]) -> None:
    post, _ = run
    local = read_dump(post / "pgl.local")
    atoms = frames_by_step(read_dump(post / "atoms.txt"))
    assert [f.step for f in local] == list(atoms)
    for frame in local:
        assert frame.columns == PGL_COLUMNS
        atom_frame = atoms[frame.step]
        ids = frame.columns_of(PGL_ID1, PGL_ID2).astype(np.int64)
        assert np.isin(ids, atom_frame.column("id")).all()
        assert set(np.unique(frame.column(PGL_PERIODIC))) <= {0.0, 1.0}
        assert (np.linalg.norm(frame.columns_of(*PGL_FN), axis=1) > 0.0).all()
        assert (frame.column(PGL_DELTA) > 0.0).all()
        pairs = {tuple(p) for p in np.sort(ids, axis=1).tolist()}
        assert len(pairs) == frame.n_rows  # each contact once, also across ranks and periodic images
        assert pairs == _touching_pairs(atom_frame)
        # pos 1-3 are the positions of the first particle (dump local prints 6 significant digits)
        row_of_id = np.argsort(atom_frame.column("id"))
        first = row_of_id[np.searchsorted(atom_frame.column("id")[row_of_id], ids[:, 0])]
        np.testing.assert_allclose(
            frame.columns_of(*PGL_POS1), atom_frame.columns_of("x", "y", "z")[first], atol=1e-8
        )
    assert local[-1].n_rows > 50


def _touching_pairs(frame: DumpFrame) -> set[tuple[int, int]]:
    """Id pairs of overlapping spheres (periodic in x, y), from positions and radii of an atom dump."""
    lo, hi = frame.box_m[:, 0], frame.box_m[:, 1]
    length = hi - lo
    xyz = frame.columns_of("x", "y", "z") - lo
    xyz[:, :2] = np.mod(xyz[:, :2], length[:2])
    radius, ids = frame.column("radius"), frame.column("id").astype(np.int64)
    tree = cKDTree(xyz, boxsize=[length[0], length[1], 10.0 * length[2]])
    pairs = tree.query_pairs(2.0 * radius.max(), output_type="ndarray")
    gap = xyz[pairs[:, 0]] - xyz[pairs[:, 1]]
    gap[:, :2] -= length[:2] * np.round(gap[:, :2] / length[:2])
    touching = pairs[np.linalg.norm(gap, axis=1) < radius[pairs[:, 0]] + radius[pairs[:, 1]]]
    return {tuple(p) for p in np.sort(ids[touching], axis=1).tolist()}


@pytest.mark.liggghts
def test_per_rank_files_merge_to_the_single_file(run: tuple[Path, int]) -> None:
    post, nprocs = run
    text_ranks = dump_files(post / "atoms_%.txt")
    assert [p.name for p in text_ranks] == [f"atoms_{r}.txt" for r in range(nprocs)]
    single = read_dump(post / "atoms.txt")
    _assert_same_frames(read_dump(text_ranks), single)
    _assert_same_frames(read_dump(dump_files(post / "atoms_%.bin"), ATOM_COLUMNS), single)
    step_rank = dump_files(post / "step_*_%.bin")
    assert [p.name for p in step_rank[: 2 * nprocs]] == [
        f"step_{s}_{r}.bin" for s in (50, 100) for r in range(nprocs)
    ]
    _assert_same_frames(read_dump(step_rank, ATOM_COLUMNS), single)


@pytest.mark.liggghts
def test_merge_rejects_duplicate_ids_and_missing_frames(run: tuple[Path, int], tmp_path: Path) -> None:
    post, _ = run
    with pytest.raises(ValueError, match=r"step 50: \d+ duplicated atom ids"):
        read_dump([post / "atoms.txt", post / "atoms_0.txt"])
    content = (post / "atoms_0.txt").read_bytes()
    short = tmp_path / "atoms_1.txt"
    short.write_bytes(content[: frame_offsets(content)[-1]])  # cut at a frame boundary: a valid file
    assert len(read_dump(short)) == 6
    with pytest.raises(ValueError, match="step 350 found in 1 files"):
        read_dump([post / "atoms.txt", short])


@pytest.mark.liggghts
def test_truncated_text_dump(run: tuple[Path, int], tmp_path: Path) -> None:
    post, _ = run
    content = (post / "atoms.txt").read_bytes()
    starts = frame_offsets(content)
    cuts = {
        "mid-frame": (starts[3] + starts[4]) // 2,
        "after a full row": content.rfind(b"\n", 0, starts[4] - 1) + 1,
        "mid-header": starts[3] + 40,
    }
    for what, cut in cuts.items():
        path = tmp_path / f"cut_{what.replace(' ', '_')}.txt"
        path.write_bytes(content[:cut])
        with pytest.raises(ValueError, match=rf"{path.name}: frame 3 \(step {FRAME3_STEP}\)"):
            read_text_dump(path)
    local = (post / "pgl.local").read_bytes()
    path = tmp_path / "cut.local"
    path.write_bytes(local[: len(local) - 100])
    with pytest.raises(ValueError, match=r"cut\.local: frame 6 \(step 350\)"):
        read_dump(path)


def _replace_token(line: bytes, index: int, token: bytes) -> bytes:
    tokens = line.split(b" ")
    tokens[index] = token
    return b" ".join(tokens)


@pytest.mark.liggghts
def test_malformed_text_dump(run: tuple[Path, int], tmp_path: Path) -> None:
    post, _ = run
    content = (post / "atoms.txt").read_bytes()
    starts = frame_offsets(content)
    lines = content[starts[2] : starts[3]].split(b"\n")
    row = 9 + 5  # 9 header lines, then row 5 of frame 2
    edits = {
        "short_row": (
            [*lines[:row], lines[row].rsplit(b" ", 2)[0] + b" ", *lines[row + 1 :]],
            "has 12 fields",
        ),
        "long_row": ([*lines[:row], lines[row] + b"1.5 ", *lines[row + 1 :]], "has 14 fields"),
        "not_a_number": (
            [*lines[:row], _replace_token(lines[row], 4, b"1.2.3"), *lines[row + 1 :]],
            "'1.2.3'",
        ),
        "no_count_line": ([*lines[:2], *lines[4:]], "expected 'ITEM: NUMBER OF ATOMS'"),
        "bad_box": ([*lines[:5], b"0 0.008 1", *lines[6:]], "box bounds need 3 lines of 2 numbers"),
        "no_columns_line": ([*lines[:8], *lines[9:]], "expected 'ITEM: ATOMS'"),
    }
    for name, (edited, message) in edits.items():
        path = tmp_path / f"{name}.txt"
        path.write_bytes(content[: starts[2]] + b"\n".join(edited) + content[starts[3] :])
        with pytest.raises(ValueError, match=rf"{name}\.txt: frame 2 \(step 150\): .*{message}"):
            read_text_dump(path)


@pytest.mark.liggghts
def test_truncated_or_mislabelled_binary_dump(run: tuple[Path, int], tmp_path: Path) -> None:
    post, _ = run
    content = (post / "atoms.bin").read_bytes()
    sizes = [
        100 + 4 * len(chunks) + 8 * sum(chunks) for _, _, _, chunks in _binary_headers(post / "atoms.bin")
    ]
    frame3 = sum(sizes[:3])
    cuts = {"header": frame3 + 30, "data": frame3 + sizes[3] // 2, "last byte": frame3 + sizes[3] - 1}
    for what, cut in cuts.items():
        path = tmp_path / f"cut_{what.replace(' ', '_')}.bin"
        path.write_bytes(content[:cut])
        pattern = rf"{path.name}: frame 3 \(step ({FRAME3_STEP}|unknown)\): file ends inside"
        with pytest.raises(ValueError, match=pattern):
            read_binary_dump(path, ATOM_COLUMNS)
    path = tmp_path / "whole.bin"
    path.write_bytes(content[:frame3])
    assert [f.step for f in read_binary_dump(path, ATOM_COLUMNS)] == [50, 100, 150]
    with pytest.raises(ValueError, match=r"frame 0 \(step 50\): 13 values per atom .* 12 column names"):
        read_binary_dump(post / "atoms.bin", ATOM_COLUMNS[:-1])
    with pytest.raises(ValueError, match="pass columns="):
        read_dump(post / "atoms.bin")
    with pytest.raises(ValueError, match=r"frame 0 \(step unknown\): not a LIGGGHTS binary dump"):
        read_binary_dump(post / "atoms.txt", ATOM_COLUMNS)


# ---------------------------------------------------------------------------------------- synthetic


def _text_frame(step: int, rows: list[str], columns: str = "c_a c_b", kind: str = "ENTRIES") -> str:
    count = "ATOMS" if kind == "ATOMS" else "ENTRIES"
    header = f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {count}\n{len(rows)}\nITEM: BOX BOUNDS pp pp ff\n"
    box = "0 1\n-1 2\n0 3\n"
    return header + box + f"ITEM: {kind} {columns} \n" + "".join(f"{r} \n" for r in rows)


def test_zero_row_frames_nan_and_column_access(tmp_path: Path) -> None:
    path = tmp_path / "local.txt"
    path.write_text(_text_frame(0, []) + _text_frame(10, ["1 nan", "-nan -2.5e-3"]) + _text_frame(20, []))
    frames = read_text_dump(path)
    assert [(f.step, f.n_rows) for f in frames] == [(0, 0), (10, 2), (20, 0)]
    assert frames[0].data.shape == (0, 2)
    np.testing.assert_array_equal(frames[1].box_m, [[0, 1], [-1, 2], [0, 3]])
    np.testing.assert_array_equal(frames[1].column("c_b"), [np.nan, -2.5e-3])
    np.testing.assert_array_equal(frames[1].columns_of("c_b", "c_a"), [[np.nan, 1.0], [-2.5e-3, np.nan]])
    with pytest.raises(ValueError, match="no column 'x'; available columns: c_a, c_b"):
        frames[1].column("x")
    assert not frames[1].data.flags.writeable
    assert read_text_dump(_write(tmp_path / "empty.txt", "")) == []


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_padded_formats_and_row_field_counts(tmp_path: Path) -> None:
    # dump_modify format with field widths pads with several spaces; tabs are whitespace too
    padded = _text_frame(1, ["    1      2.5", "\t3 -4e-2"]) + _text_frame(2, ["5 6"])
    frames = read_text_dump(_write(tmp_path / "padded.txt", padded))
    np.testing.assert_array_equal(frames[0].data, [[1, 2.5], [3, -0.04]])
    np.testing.assert_array_equal(frames[1].data, [[5, 6]])
    crlf = tmp_path / "crlf.txt"
    crlf.write_bytes(padded.replace("\n", "\r\n").encode())
    for frame, expected in zip(read_text_dump(crlf), frames, strict=True):
        assert frame.columns == expected.columns
        np.testing.assert_array_equal(frame.data, expected.data)
    # one value too many on a row without the trailing space must not slip through
    extra = _text_frame(1, ["1 2"]) + _text_frame(2, ["3 4", "5 6"]).replace("5 6 \n", "5 6 7\n")
    with pytest.raises(ValueError, match=r"frame 1 \(step 2\): row 1 \(line 21 of the file\) has 3 fields"):
        read_text_dump(_write(tmp_path / "extra.txt", extra))


def test_columns_may_change_between_frames(tmp_path: Path) -> None:
    text = _text_frame(1, ["1 2"]) + _text_frame(2, ["3 4 5"], "c_a c_b c_c") + _text_frame(3, ["6 7"])
    frames = read_text_dump(_write(tmp_path / "mixed.txt", text))
    assert [f.columns for f in frames] == [("c_a", "c_b"), ("c_a", "c_b", "c_c"), ("c_a", "c_b")]
    np.testing.assert_array_equal(frames[1].data, [[3, 4, 5]])
    with pytest.raises(ValueError, match=r"frame 1 \(step 2\): columns"):
        read_dump(tmp_path / "mixed.txt", columns=("c_a", "c_b"))


def test_merge_sorts_by_id(tmp_path: Path) -> None:
    a = _write(tmp_path / "d_0.txt", _text_frame(5, ["3 0.3", "1 0.1"], "id x", "ATOMS"))
    b = _write(tmp_path / "d_1.txt", _text_frame(5, ["2 0.2"], "id x", "ATOMS"))
    (frame,) = read_dump([a, b])
    np.testing.assert_array_equal(frame.data, [[1, 0.1], [2, 0.2], [3, 0.3]])


def test_binary_chunks_and_triclinic_box(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    data = [rng.standard_normal((n, 3)) for n in (5, 0, 7)]
    path = tmp_path / "synthetic.bin"
    frames_bytes = [binary_frame(10 * k, d, nchunk=k + 1) for k, d in enumerate(data)]
    path.write_bytes(b"".join(frames_bytes) + binary_frame(30, data[0], 2, tilt=(0.1, 0.2, 0.3)))
    frames = read_binary_dump(path, ("a", "b", "c"))
    assert [(f.step, f.n_rows) for f in frames] == [(0, 5), (10, 0), (20, 7), (30, 5)]
    for frame, expected in zip(frames, [*data, data[0]], strict=True):
        np.testing.assert_array_equal(frame.data, expected)
    np.testing.assert_array_equal(frames[0].box_m, [[0, 1], [0, 2], [0, 3]])
    assert frames[0].tilt is None
    np.testing.assert_array_equal(frames[3].tilt, [0.1, 0.2, 0.3])


def test_triclinic_text_box(tmp_path: Path) -> None:
    text = _text_frame(1, ["1 2"]).replace("BOX BOUNDS pp", "BOX BOUNDS xy xz yz pp")
    text = text.replace("0 1\n-1 2\n0 3\n", "0 1 0.1\n-1 2 0\n0 3 -0.2\n")
    (frame,) = read_text_dump(_write(tmp_path / "tri.txt", text))
    np.testing.assert_array_equal(frame.box_m, [[0, 1], [-1, 2], [0, 3]])
    np.testing.assert_array_equal(frame.tilt, [0.1, 0.0, -0.2])


def test_dump_files_sorts_numerically(tmp_path: Path) -> None:
    for name in [
        "a_100.bin",
        "a_5.bin",
        "a_10.bin",
        "a_10_1.bin",
        "a_10_0.bin",
        "a_5_1.bin",
        "a_x.bin",
        "b_7.bin",
    ]:
        (tmp_path / name).touch()
    assert [p.name for p in dump_files(tmp_path / "a_*.bin")] == ["a_5.bin", "a_10.bin", "a_100.bin"]
    assert [p.name for p in dump_files(tmp_path / "a_*_%.bin")] == ["a_5_1.bin", "a_10_0.bin", "a_10_1.bin"]
    assert dump_files(tmp_path / "a_5.bin") == [tmp_path / "a_5.bin"]
    assert dump_files(tmp_path / "none_*.bin") == []


def test_frames_by_step_rejects_repeated_steps() -> None:
    frame = DumpFrame(1, np.zeros((3, 2)), ("a",), np.zeros((0, 1)))
    with pytest.raises(ValueError, match="step 1 occurs more than once"):
        frames_by_step([frame, frame])
    with pytest.raises(ValueError, match="does not match 2 columns"):
        DumpFrame(1, np.zeros((3, 2)), ("a", "b"), np.zeros((4, 1)))
