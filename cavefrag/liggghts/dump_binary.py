"""Reader for LIGGGHTS binary ``dump custom`` files (``*.bin``); layout in :mod:`cavefrag.liggghts.dumps`."""

from __future__ import annotations

import os
import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from cavefrag.liggghts.dump_frame import (
    DumpFrame,
    FrameError,
    StrPath,
    frame_label,
)

_BIN_HEADER = struct.Struct("<qqi6i6d")
_BIN_TILT = struct.Struct("<3d")
_BIN_SIZES = struct.Struct("<ii")
_BIN_INT = struct.Struct("<i")
_FLOAT = np.dtype("<f8")


def _need(size: int, pos: int, n_bytes: int, what: str) -> None:
    if pos + n_bytes > size:
        raise FrameError(
            f"file ends inside the {what} (needs {n_bytes} bytes at offset {pos}, file has {size})"
        )


class _BinaryFile:
    """Sequential reads from a binary dump, each checked against the file's size first.

    Only the bytes of the frame being decoded are read (no memory map: the pages of a mapped file
    would count towards the reader's resident memory)."""

    def __init__(self, handle: BinaryIO, size: int) -> None:
        self.handle, self.size, self.pos = handle, size, 0

    def take(self, n_bytes: int, what: str) -> bytes:
        """The next ``n_bytes`` bytes (FrameError naming ``what`` if the file ends before)."""
        _need(self.size, self.pos, n_bytes, what)
        data = self.handle.read(n_bytes)
        if len(data) != n_bytes:
            raise FrameError(f"file ends inside the {what} (it shrank while being read)")
        self.pos += n_bytes
        return data

    def take_floats(self, count: int, what: str) -> NDArray[np.float64]:
        """The next ``count`` float64 values, read straight into a new array."""
        _need(self.size, self.pos, count * _FLOAT.itemsize, what)
        out = np.empty(count, dtype=_FLOAT)
        if self.handle.readinto(memoryview(out).cast("B")) != out.nbytes:
            raise FrameError(f"file ends inside the {what} (it shrank while being read)")
        self.pos += out.nbytes
        return out

    def step_at(self, pos: int) -> int | None:
        """The step of the frame starting at ``pos``, None if unreadable (for error messages)."""
        if pos + _BIN_HEADER.size > self.size:
            return None
        self.handle.seek(pos)
        raw = self.handle.read(_BIN_HEADER.size)
        if len(raw) != _BIN_HEADER.size:
            return None
        step, natoms, triclinic, *rest = _BIN_HEADER.unpack(raw)
        return step if _plausible_header(natoms, triclinic, rest[:6]) else None


@dataclass(frozen=True, eq=False)
class _BinaryHeader:
    """Header of one binary frame."""

    step: int
    natoms: int
    box_m: NDArray[np.float64]
    tilt: NDArray[np.float64] | None
    size_one: int
    nchunk: int


def _plausible_header(natoms: int, triclinic: int, flags: Sequence[int]) -> bool:
    """Whether the leading binary header fields look like a LIGGGHTS dump (guards against text files)."""
    return triclinic in (0, 1) and natoms >= 0 and all(0 <= f <= 3 for f in flags)


def _binary_header(src: _BinaryFile) -> _BinaryHeader:
    """Decode the binary frame header at the reader's position (left at the first chunk)."""
    step, natoms, triclinic, *rest = _BIN_HEADER.unpack(src.take(_BIN_HEADER.size, "frame header"))
    flags, box = rest[:6], rest[6:]
    if not _plausible_header(natoms, triclinic, flags):
        raise FrameError(
            f"not a LIGGGHTS binary dump header (natoms {natoms}, triclinic {triclinic}, boundary {flags})"
        )
    tilt = None
    if triclinic:
        tilt = np.array(_BIN_TILT.unpack(src.take(_BIN_TILT.size, "tilt factors")))
    size_one, nchunk = _BIN_SIZES.unpack(src.take(_BIN_SIZES.size, "frame header"))
    if size_one < 1 or nchunk < 0:
        raise FrameError(f"bad header values size_one {size_one}, nchunk {nchunk}")
    return _BinaryHeader(step, natoms, np.reshape(box, (3, 2)), tilt, size_one, nchunk)


def _binary_chunks(src: _BinaryFile, nchunk: int) -> list[NDArray[np.float64]]:
    """The ``nchunk`` float64 chunks at the reader's position."""
    chunks = []
    for k in range(nchunk):
        (n,) = _BIN_INT.unpack(src.take(_BIN_INT.size, f"size of chunk {k}"))
        if n < 0:
            raise FrameError(f"negative size {n} of chunk {k}")
        chunks.append(src.take_floats(n, f"data of chunk {k} of {nchunk}"))
    return chunks


def _binary_frame(src: _BinaryFile, columns: tuple[str, ...]) -> DumpFrame:
    """Decode the binary frame at the reader's position (left at the next frame)."""
    head = _binary_header(src)
    if head.size_one != len(columns):
        raise FrameError(
            f"{head.size_one} values per atom in the file, but {len(columns)} column names given: {columns}"
        )
    chunks = _binary_chunks(src, head.nchunk)
    n_values = sum(c.size for c in chunks)
    if n_values != head.natoms * head.size_one:
        raise FrameError(f"{n_values} values for natoms {head.natoms} x size_one {head.size_one}")
    if len(chunks) == 1:
        data = chunks[0]  # already a fresh array: no copy
    else:
        data = np.concatenate(chunks) if chunks else np.empty(0)
    return DumpFrame(head.step, head.box_m, columns, data.reshape(head.natoms, head.size_one), head.tilt)


def _binary_frames(path: Path, columns: tuple[str, ...]) -> Iterator[DumpFrame]:
    with path.open("rb") as handle:
        src = _BinaryFile(handle, os.fstat(handle.fileno()).st_size)
        index = 0
        while src.pos < src.size:
            start = src.pos
            try:
                frame = _binary_frame(src, columns)
            except FrameError as exc:
                raise ValueError(f"{frame_label(path, index, src.step_at(start))}: {exc}") from None
            yield frame
            index += 1


def iter_binary_dump(path: StrPath, columns: Sequence[str]) -> Iterator[DumpFrame]:
    """The frames of a LIGGGHTS 3.8 binary ``dump custom`` file (``*.bin``), lazily, in file order.

    Each frame is read from the file when the iterator reaches it, so one frame at a time is in
    memory (the caller decides whether to keep it). The checks and error messages are those of
    :func:`read_binary_dump`; an error in a frame is raised when the iterator reaches that frame,
    after the frames before it have been returned. A missing file raises at the call.
    """
    path = Path(path)
    path.stat()  # a missing file fails here, not at the first frame
    return _binary_frames(path, tuple(columns))


def read_binary_dump(path: StrPath, columns: Sequence[str]) -> list[DumpFrame]:
    """All frames of a LIGGGHTS 3.8 binary ``dump custom`` file (``*.bin``), in file order.

    The file holds no column names: ``columns`` are the attributes of the dump command, in order; their
    number must equal the file's values per atom (size_one). Chunks of several MPI ranks are
    concatenated in rank order. A truncated or corrupt file raises ValueError naming file, frame, step.
    ``list(iter_binary_dump(path, columns))``; use :func:`iter_binary_dump` to hold one frame at a time.
    """
    return list(iter_binary_dump(path, columns))


# ----------------------------------------------------------------------------------- several files
