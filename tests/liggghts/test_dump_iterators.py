"""The lazy dump readers (``iter_text_dump``, ``iter_binary_dump``, ``iter_dump_file``; docs/design.md §12).

They must give exactly the frames of ``read_text_dump`` / ``read_binary_dump`` (real LIGGGHTS 3.8
output of tests/liggghts/data/liggghts/in.dumps on 1 and 2 MPI ranks, and synthetic files), read the
file only as far as the frame asked for (the frames before a truncated or corrupt one come out before
the error, which is the list reader's), and hold about one frame in memory at a time.
"""

from __future__ import annotations

import tracemalloc
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from cavefrag.liggghts.dumps import (
    DumpFrame,
    iter_binary_dump,
    iter_dump_file,
    iter_text_dump,
    read_binary_dump,
    read_dump_file,
    read_text_dump,
)
from tests.liggghts.dump_samples import ATOM_COLUMNS, binary_frame, frame_offsets, run_dumps_deck

CHUNKS = [1, 7, 4096, 1 << 20]  # bytes iter_text_dump reads at a time: ITEM: split, frames across reads


@pytest.fixture(scope="module", params=[1, 2], ids=["1rank", "2ranks"])
def post(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Directory ``post`` with the dumps of one LIGGGHTS run of in.dumps (about a second)."""
    return run_dumps_deck(request.param, tmp_path_factory.mktemp(f"iter_{request.param}rank"))


def assert_same_frames(new: Iterator[DumpFrame], old: list[DumpFrame]) -> None:
    """``new`` yields the frames of ``old``: steps, columns, boxes, tilts and data, bit for bit."""
    n = 0
    for a, b in zip(new, old, strict=True):
        assert (a.step, a.columns, a.n_rows) == (b.step, b.columns, b.n_rows)
        np.testing.assert_array_equal(a.box_m, b.box_m, strict=True)
        np.testing.assert_array_equal(a.data, b.data, strict=True)
        assert (a.tilt is None) == (b.tilt is None)
        if a.tilt is not None:
            np.testing.assert_array_equal(a.tilt, b.tilt, strict=True)
        assert not a.data.flags.writeable
        n += 1
    assert n == len(old)


def _error(call: Callable[[], object]) -> str:
    with pytest.raises(ValueError) as info:
        call()
    return str(info.value)


def _steps_before_error(frames: Iterator[DumpFrame]) -> tuple[list[int], str]:
    """Steps of the frames an iterator yields before it raises, and the error."""
    steps = []
    with pytest.raises(ValueError) as info:
        for frame in frames:
            steps.append(frame.step)
    return steps, str(info.value)


# ------------------------------------------------------------------------------------- real LIGGGHTS


@pytest.mark.liggghts
def test_iterators_give_the_list_readers_frames(post: Path) -> None:
    text_files = sorted(post.glob("*.txt")) + sorted(post.glob("*.local"))
    binary_files = sorted(post.glob("*.bin"))
    assert len(text_files) >= 4 and len(binary_files) >= 3
    for path in text_files:
        if path.name == "natoms.txt":
            continue
        old = read_text_dump(path)
        assert old, path
        for chunk in CHUNKS:
            assert_same_frames(iter_text_dump(path, chunk_bytes=chunk), old)
        assert_same_frames(iter_dump_file(path), read_dump_file(path))
    for path in binary_files:
        assert_same_frames(iter_binary_dump(path, ATOM_COLUMNS), read_binary_dump(path, ATOM_COLUMNS))
        assert_same_frames(iter_dump_file(path, ATOM_COLUMNS), read_dump_file(path, ATOM_COLUMNS))


@pytest.mark.liggghts
def test_cut_or_corrupt_real_dumps_fail_like_the_list_readers(post: Path, tmp_path: Path) -> None:
    content = (post / "atoms.txt").read_bytes()
    starts = frame_offsets(content)
    lines = content[starts[2] : starts[3]].split(b"\n")
    row = 9 + 5
    variants = {
        "mid_frame": content[: (starts[3] + starts[4]) // 2],
        "after_a_row": content[: content.rfind(b"\n", 0, starts[4] - 1) + 1],
        "mid_header": content[: starts[3] + 40],
        "long_row": content[: starts[2]]
        + b"\n".join([*lines[:row], lines[row] + b"1.5 ", *lines[row + 1 :]])
        + content[starts[3] :],
        "no_count_line": content[: starts[2]] + b"\n".join([*lines[:2], *lines[4:]]) + content[starts[3] :],
    }
    for name, data in variants.items():
        path = tmp_path / f"{name}.txt"
        path.write_bytes(data)
        expected = _error(lambda path=path: read_text_dump(path))
        for chunk in CHUNKS:
            steps, message = _steps_before_error(iter_text_dump(path, chunk_bytes=chunk))
            assert message == expected, (name, chunk)
            index = 2 if name in ("long_row", "no_count_line") else 3
            assert steps == [f.step for f in read_text_dump(post / "atoms.txt")][:index], name
    binary = (post / "atoms.bin").read_bytes()
    path = tmp_path / "cut.bin"
    path.write_bytes(binary[: len(binary) - 100])
    steps, message = _steps_before_error(iter_binary_dump(path, ATOM_COLUMNS))
    assert message == _error(lambda: read_binary_dump(path, ATOM_COLUMNS))
    assert len(steps) == len(read_binary_dump(post / "atoms.bin", ATOM_COLUMNS)) - 1
    expected = _error(lambda: read_dump_file(post / "atoms.txt", ATOM_COLUMNS[:-1]))
    assert _error(lambda: list(iter_dump_file(post / "atoms.txt", ATOM_COLUMNS[:-1]))) == expected
    assert "frame 0 (step 50): columns" in expected


# ---------------------------------------------------------------------------------------- synthetic


def _text_frame(step: int, data: np.ndarray) -> bytes:
    columns = " ".join(f"c_{k}" for k in range(data.shape[1]))
    header = f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{data.shape[0]}\nITEM: BOX BOUNDS pp pp ff\n"
    rows = "".join(" ".join(repr(float(v)) for v in row) + " \n" for row in data)
    return (header + "0 1\n-1 2\n0 3\n" + f"ITEM: ENTRIES {columns} \n" + rows).encode()


def _edit_row(frame: bytes, row: int, replacement: bytes) -> bytes:
    """``frame`` (one text frame) with data row ``row`` replaced by ``replacement``."""
    lines = frame.split(b"\n")
    lines[9 + row] = replacement
    return b"\n".join(lines)


def test_binary_frames_before_a_truncated_frame_come_out_first(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    data = [rng.standard_normal((n, 3)) for n in (4, 0, 6, 5)]
    frames = [
        binary_frame(0, data[0]),
        binary_frame(10, data[1], nchunk=2),
        binary_frame(20, data[2], nchunk=3, tilt=(0.1, 0.2, 0.3)),
        binary_frame(30, data[3]),
    ]
    whole = tmp_path / "whole.bin"
    whole.write_bytes(b"".join(frames))
    assert_same_frames(iter_binary_dump(whole, "abc"), read_binary_dump(whole, ("a", "b", "c")))
    for name, cut in {"header": 30, "data": len(frames[2]) - 9}.items():
        path = tmp_path / f"cut_{name}.bin"
        path.write_bytes(b"".join(frames[:2]) + frames[2][:cut])  # truncated after frame 1, in frame 2
        frames_iter = iter_binary_dump(path, ("a", "b", "c"))
        first = next(frames_iter)  # lazy: the cut frame 2 is not read yet
        np.testing.assert_array_equal(first.data, data[0])
        steps, message = _steps_before_error(frames_iter)
        assert steps == [10]
        assert message == _error(lambda path=path: read_binary_dump(path, ("a", "b", "c")))
        assert f"{path.name}: frame 2 (step " in message and "file ends inside" in message
    corrupt = tmp_path / "corrupt.bin"  # frame 2 cut short, frame 3 read from the wrong offset
    corrupt.write_bytes(b"".join(frames[:2]) + frames[2][:30] + frames[3])
    steps, message = _steps_before_error(iter_binary_dump(corrupt, ("a", "b", "c")))
    assert steps == [0, 10]
    assert message == _error(lambda: read_binary_dump(corrupt, ("a", "b", "c")))
    wrong = _error(lambda: list(iter_binary_dump(whole, ("a", "b"))))
    assert wrong == _error(lambda: read_binary_dump(whole, ("a", "b")))
    assert "frame 0 (step 0): 3 values per atom in the file, but 2 column names" in wrong
    (tmp_path / "empty.bin").write_bytes(b"")
    assert list(iter_binary_dump(tmp_path / "empty.bin", "abc")) == []
    with pytest.raises(FileNotFoundError):
        iter_binary_dump(tmp_path / "missing.bin", "abc")  # at the call, not at the first frame


def test_text_frames_before_a_bad_frame_come_out_first(tmp_path: Path) -> None:
    rng = np.random.default_rng(4)
    data = [rng.standard_normal((n, 2)) for n in (3, 0, 4, 2)]
    frames = [_text_frame(10 * k, d) for k, d in enumerate(data)]
    whole = tmp_path / "whole.txt"
    whole.write_bytes(b"".join(frames))
    for chunk in CHUNKS:
        assert_same_frames(iter_text_dump(whole, chunk_bytes=chunk), read_text_dump(whole))
    bad = {
        "cut": b"".join(frames[:2]) + frames[2][:-5],
        "bad_row": b"".join(frames[:2]) + _edit_row(frames[2], 1, b"1.5 x 2.5 ") + frames[3],
        "short_header": b"".join(frames[:2])
        + frames[2].replace(b"ITEM: NUMBER OF ENTRIES\n4\n", b"")
        + frames[3],
        "extra_row": b"".join(frames[:2]) + frames[2].replace(b"ENTRIES\n4\n", b"ENTRIES\n3\n") + frames[3],
    }
    for name, content in bad.items():
        path = tmp_path / f"{name}.txt"
        path.write_bytes(content)
        expected = _error(lambda path=path: read_text_dump(path))
        assert f"{name}.txt: frame 2 (step 20)" in expected, expected
        for chunk in CHUNKS:
            steps, message = _steps_before_error(iter_text_dump(path, chunk_bytes=chunk))
            assert (steps, message) == ([0, 10], expected), (name, chunk)
    # the line numbers of a bad row count the lines of the frames already dropped from memory
    head = b"".join(frames[:3])
    path = tmp_path / "extra.txt"
    path.write_bytes(head + _edit_row(frames[3], 1, b"1 2 3 "))
    expected = _error(lambda: read_text_dump(path))
    line = head.count(b"\n") + 9 + 2  # the header of frame 3, then its row 1
    assert f"row 1 (line {line} of the file) has 3 fields" in expected, expected
    for chunk in CHUNKS:
        assert _error(lambda chunk=chunk: list(iter_text_dump(path, chunk_bytes=chunk))) == expected
    (tmp_path / "empty.txt").write_bytes(b"")
    assert list(iter_text_dump(tmp_path / "empty.txt")) == []
    with pytest.raises(FileNotFoundError):
        iter_text_dump(tmp_path / "missing.txt")


def _peak_bytes(consume: Callable[[], object]) -> int:
    """Peak of the memory traced by tracemalloc (numpy arrays and Python objects) while ``consume``."""
    tracemalloc.start()
    try:
        consume()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def _walk(frames: Iterator[DumpFrame]) -> int:
    return sum(frame.n_rows for frame in frames)


def test_iterators_hold_about_one_frame_in_memory(tmp_path: Path) -> None:
    """Walking all frames of a 20-frame dump, keeping none, peaks near one frame; the list readers
    hold them all (a test of what is held, not of time)."""
    rng = np.random.default_rng(5)
    block = rng.standard_normal((20_000, 8))  # 1.28 MB a binary frame, ~3 MB a text frame
    n_frames = 20
    binary, text = tmp_path / "big.bin", tmp_path / "big.txt"
    with binary.open("wb") as out:
        for k in range(n_frames):
            out.write(binary_frame(k, block + k, nchunk=2))
    text_frame = _text_frame(0, block)
    with text.open("wb") as out:
        for k in range(n_frames):
            out.write(text_frame.replace(b"TIMESTEP\n0\n", f"TIMESTEP\n{k}\n".encode(), 1))
    frame_bytes, text_bytes = block.nbytes, len(text_frame)
    columns = tuple("abcdefgh")
    assert _walk(iter_binary_dump(binary, columns)) == n_frames * block.shape[0]
    # measured: 2.0 (first frame; its two chunks and their concatenation) and 3.0 frames (walk)
    assert _peak_bytes(lambda: next(iter_binary_dump(binary, columns))) < 3 * frame_bytes
    assert _peak_bytes(lambda: _walk(iter_binary_dump(binary, columns))) < 5 * frame_bytes
    assert _peak_bytes(lambda: read_binary_dump(binary, columns)) > n_frames * frame_bytes
    # measured: 3.2 and 4.5 text frames (read window, block, parsed arrays); the list reader 57
    assert _peak_bytes(lambda: next(iter_text_dump(text))) < 6 * text_bytes
    assert _peak_bytes(lambda: _walk(iter_text_dump(text))) < 8 * text_bytes
    assert _peak_bytes(lambda: read_text_dump(text)) > n_frames * text_bytes
