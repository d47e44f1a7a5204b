"""Readers for LIGGGHTS 3.8 (LAMMPS-2013 layout) dump files: ``dump custom`` text and binary, ``dump local``.

A dump file holds one or more snapshots (frames). Every frame becomes a :class:`DumpFrame` with the time
step, the box, the column names and a ``(n_rows, n_columns)`` float64 array. Rows are atoms
(``dump custom``) or local entries such as contacts (``dump local`` of ``compute pair/gran/local``).

Text layout (``dump custom`` / ``dump local``), per frame::

    ITEM: TIMESTEP
    <step>
    ITEM: NUMBER OF ATOMS            (dump local: ITEM: NUMBER OF ENTRIES)
    <n>
    ITEM: BOX BOUNDS pp pp ff        (triclinic: ITEM: BOX BOUNDS xy xz yz pp pp ff, 3 numbers a line)
    <xlo> <xhi>
    <ylo> <yhi>
    <zlo> <zhi>
    ITEM: ATOMS id type x ...        (dump local: ITEM: ENTRIES c_pgl[1] c_pgl[2] ...)
    <n rows, whitespace separated; LIGGGHTS ends every row with a space>

Binary layout (``dump custom`` to a ``*.bin`` file; native byte order, read as little-endian (x86-64),
no padding), per frame:
int64 step, int64 natoms, int32 triclinic, 6 int32 boundary flags (0 p, 1 f, 2 s, 3 m), 6 float64 box
(xlo xhi ylo yhi zlo zhi), [3 float64 tilt xy xz yz if triclinic], int32 size_one (values per atom),
int32 nchunk, then nchunk times (int32 n = number of float64 values, n float64). A single file written
by P MPI ranks has nchunk = P (one chunk per rank, rows in rank order); a per-rank file (``%`` in the
dump filename) has nchunk = 1 and natoms counts only that file's atoms.

File names: ``*`` in a dump filename is replaced by the step (one file per snapshot, not zero-padded
unless ``dump_modify pad``), ``%`` by the MPI rank ``0 .. P-1`` (one file per rank, rank 0 included when
running serially): ``post/atoms_*_%.bin`` -> ``post/atoms_1000_0.bin``, ``post/atoms_1000_1.bin``, ...

Frames of one step found in several files (per-rank output) are merged by :func:`read_dump`.

Reading is vectorised: the frame headers are located with ``bytes.find`` (a loop over frames, not
rows), the row count of every frame is checked by counting newlines, and numeric blocks are parsed by
the pandas C parser (single-space separated as LIGGGHTS writes it; any whitespace as a fallback).
:func:`read_text_dump` reads a text file whole and parses the blocks of consecutive frames with the same
columns in one call; a binary file is read frame by frame, each rank's chunk straight into an array.

Streaming (docs/design.md §12): :func:`iter_text_dump`, :func:`iter_binary_dump` and :func:`iter_dump_file`
return the same frames lazily, reading the file as the iterator advances, so a reader that keeps only
what it needs of each frame holds one frame in memory at a time, however long the run; the ``read_*``
functions return lists of all frames.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Iterator, Sequence
from os import PathLike
from pathlib import Path

import numpy as np

from cavefrag.liggghts.dump_binary import iter_binary_dump, read_binary_dump
from cavefrag.liggghts.dump_frame import BINARY_SUFFIX, DumpFrame, StrPath, frame_label
from cavefrag.liggghts.dump_text import iter_text_dump, read_text_dump


def _as_paths(paths: StrPath | Iterable[StrPath]) -> list[Path]:
    if isinstance(paths, str | PathLike):
        return [Path(paths)]
    return [Path(p) for p in paths]


def is_binary_dump(path: StrPath) -> bool:
    """True for a binary dump file name (suffix ``.bin``)."""
    return Path(path).suffix == BINARY_SUFFIX


def _checked_columns(
    frames: Iterable[DumpFrame], path: Path, columns: tuple[str, ...]
) -> Iterator[DumpFrame]:
    for index, frame in enumerate(frames):
        if frame.columns != columns:
            raise ValueError(
                f"{frame_label(path, index, frame.step)}: columns {frame.columns} differ from {columns}"
            )
        yield frame


def read_dump_file(path: StrPath, columns: Sequence[str] | None = None) -> list[DumpFrame]:
    """Frames of one dump file, text or binary by suffix; ``columns`` is required for ``.bin`` files.

    For a text file, ``columns`` (if given) must equal the column names in every frame header.
    """
    path = Path(path)
    if is_binary_dump(path):
        if columns is None:
            raise ValueError(f"{path}: a binary dump has no column names; pass columns=")
        return read_binary_dump(path, columns)
    frames = read_text_dump(path)
    return frames if columns is None else list(_checked_columns(frames, path, tuple(columns)))


def iter_dump_file(path: StrPath, columns: Sequence[str] | None = None) -> Iterator[DumpFrame]:
    """The frames of :func:`read_dump_file`, lazily (:func:`iter_text_dump`, :func:`iter_binary_dump`):
    the file is read as the iterator advances and an error is raised when it reaches the bad frame."""
    path = Path(path)
    if is_binary_dump(path):
        if columns is None:
            raise ValueError(f"{path}: a binary dump has no column names; pass columns=")
        return iter_binary_dump(path, columns)
    frames = iter_text_dump(path)
    return frames if columns is None else _checked_columns(frames, path, tuple(columns))


def _sort_by_id(frame: DumpFrame, sources: list[Path]) -> DumpFrame:
    """``frame`` with rows sorted by its ``id`` column (unchanged without one); duplicate ids raise."""
    if "id" not in frame.columns:
        return frame
    ids = frame.column("id")
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    duplicated = np.unique(sorted_ids[1:][sorted_ids[1:] == sorted_ids[:-1]])
    if duplicated.size:
        names = ", ".join(str(p) for p in sources)
        example = duplicated[:5].astype(np.int64).tolist()
        raise ValueError(
            f"step {frame.step}: {duplicated.size} duplicated atom ids (e.g. {example}) in {names}"
        )
    return DumpFrame(frame.step, frame.box_m, frame.columns, frame.data[order], frame.tilt)


def _merge_parts(parts: list[tuple[Path, int, DumpFrame]]) -> DumpFrame:
    """One frame from the frames of the same step in several files (rows concatenated, sorted by id)."""
    path0, _, first = parts[0]
    for path, index, frame in parts[1:]:
        where = frame_label(path, index, frame.step)
        if frame.columns != first.columns:
            raise ValueError(f"{where}: columns {frame.columns} differ from {first.columns} in {path0}")
        if not np.allclose(frame.box_m, first.box_m, rtol=1e-6, atol=0.0):
            raise ValueError(
                f"{where}: box {frame.box_m.tolist()} differs from {first.box_m.tolist()} in {path0}"
            )
    data = np.concatenate([frame.data for _, _, frame in parts]) if len(parts) > 1 else first.data
    merged = DumpFrame(first.step, first.box_m, first.columns, data, first.tilt)
    return _sort_by_id(merged, [path for path, _, _ in parts])


def _check_complete(groups: dict[tuple[int, int], list[tuple[Path, int, DumpFrame]]]) -> None:
    """Every merged step must come from the same number of files (a missing rank file frame raises)."""
    most = max(len(parts) for parts in groups.values())
    for (step, _), parts in groups.items():
        if len(parts) != most:
            found = ", ".join(str(p) for p, _, _ in parts)
            raise ValueError(
                f"step {step} found in {len(parts)} files ({found}); other steps in {most} files"
            )


def read_dump(paths: StrPath | Iterable[StrPath], columns: Sequence[str] | None = None) -> list[DumpFrame]:
    """Frames of one dump written to one or several files, merged by step and sorted by step.

    ``paths``: one file or several (the per-rank files of a ``%`` dump, the per-step files of a ``*``
    dump, or both); text or binary by suffix (``.bin``); ``columns`` is required for binary files.
    Frames of the same step from several files are merged (rows concatenated); the k-th occurrence of
    a step in one file is merged with the k-th occurrence in the others. Frames with an ``id`` column
    are sorted by id; duplicated ids, differing columns or boxes, or a step missing from some of the
    files raise ValueError.
    """
    path_list = _as_paths(paths)
    if not path_list:
        raise ValueError("no dump files given")
    groups: dict[tuple[int, int], list[tuple[Path, int, DumpFrame]]] = {}
    for path in path_list:
        seen: Counter[int] = Counter()
        for index, frame in enumerate(read_dump_file(path, columns)):
            groups.setdefault((frame.step, seen[frame.step]), []).append((path, index, frame))
            seen[frame.step] += 1
    if not groups:
        return []
    _check_complete(groups)
    return [_merge_parts(groups[key]) for key in sorted(groups)]


def frames_by_step(frames: Iterable[DumpFrame]) -> dict[int, DumpFrame]:
    """Frames keyed by step, in step order; a step that occurs twice raises ValueError."""
    out: dict[int, DumpFrame] = {}
    for frame in sorted(frames, key=lambda f: f.step):
        if frame.step in out:
            raise ValueError(f"step {frame.step} occurs more than once")
        out[frame.step] = frame
    return out


def _pattern_regex(name: str) -> re.Pattern[str]:
    """Regex for a dump file name with ``*`` (step) and ``%`` (rank) replaced by digit groups."""
    parts = []
    for char in name:
        if char == "*":
            parts.append(r"(?P<step>\d+)")
        elif char == "%":
            parts.append(r"(?P<rank>\d+)")
        else:
            parts.append(re.escape(char))
    return re.compile("".join(parts))


def dump_files(pattern: StrPath) -> list[Path]:
    """Existing files of a dump written with ``pattern``, the file name of the dump command.

    ``*`` in the file name stands for the step, ``%`` for the MPI rank (at most one of each; only the
    file name, not the directory, may contain them). Files are sorted numerically by (step, rank), so
    ``atoms_50.bin`` comes before ``atoms_100.bin``. Without wildcards: ``[pattern]`` if it exists.
    """
    pattern = Path(pattern)
    name = pattern.name
    if any(c in str(pattern.parent) for c in "*%"):
        raise ValueError(f"{pattern}: wildcards only allowed in the file name")
    if name.count("*") > 1 or name.count("%") > 1:
        raise ValueError(f"{pattern}: at most one '*' and one '%' in a dump file name")
    if "*" not in name and "%" not in name:
        return [pattern] if pattern.is_file() else []
    if not pattern.parent.is_dir():
        return []
    regex = _pattern_regex(name)
    found = []
    for path in pattern.parent.iterdir():
        match = regex.fullmatch(path.name)
        if match and path.is_file():
            groups = match.groupdict()
            found.append((int(groups.get("step") or 0), int(groups.get("rank") or 0), path))
    return [path for _, _, path in sorted(found)]
