"""Reader for LIGGGHTS binary ``dump custom`` files (``*.bin``); layout in :mod:`cavefrag.liggghts.dumps`."""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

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


def _binary_step_at(buf: NDArray[np.uint8], pos: int) -> int | None:
    """The step of the binary frame starting at ``pos``, None if unreadable (for error messages)."""
    if pos + _BIN_HEADER.size > buf.size:
        return None
    step, natoms, triclinic, *rest = _BIN_HEADER.unpack_from(buf, pos)
    return step if _plausible_header(natoms, triclinic, rest[:6]) else None


def _binary_header(buf: NDArray[np.uint8], pos: int) -> tuple[_BinaryHeader, int]:
    """Decode one binary frame header at ``pos``; return it and the offset of the first chunk."""
    size = buf.size
    _need(size, pos, _BIN_HEADER.size, "frame header")
    step, natoms, triclinic, *rest = _BIN_HEADER.unpack_from(buf, pos)
    flags, box = rest[:6], rest[6:]
    pos += _BIN_HEADER.size
    if not _plausible_header(natoms, triclinic, flags):
        raise FrameError(
            f"not a LIGGGHTS binary dump header (natoms {natoms}, triclinic {triclinic}, boundary {flags})"
        )
    tilt = None
    if triclinic:
        _need(size, pos, _BIN_TILT.size, "tilt factors")
        tilt = np.array(_BIN_TILT.unpack_from(buf, pos))
        pos += _BIN_TILT.size
    _need(size, pos, _BIN_SIZES.size, "frame header")
    size_one, nchunk = _BIN_SIZES.unpack_from(buf, pos)
    pos += _BIN_SIZES.size
    if size_one < 1 or nchunk < 0:
        raise FrameError(f"bad header values size_one {size_one}, nchunk {nchunk}")
    return _BinaryHeader(step, natoms, np.reshape(box, (3, 2)), tilt, size_one, nchunk), pos


def _binary_chunks(buf: NDArray[np.uint8], pos: int, nchunk: int) -> tuple[list[NDArray[np.float64]], int]:
    """The ``nchunk`` float64 chunks (views into ``buf``) starting at ``pos`` and the offset after them."""
    chunks = []
    for k in range(nchunk):
        _need(buf.size, pos, _BIN_INT.size, f"size of chunk {k}")
        (n,) = _BIN_INT.unpack_from(buf, pos)
        pos += _BIN_INT.size
        if n < 0:
            raise FrameError(f"negative size {n} of chunk {k}")
        _need(buf.size, pos, n * _FLOAT.itemsize, f"data of chunk {k} of {nchunk}")
        chunks.append(np.frombuffer(buf, dtype=_FLOAT, count=n, offset=pos))
        pos += n * _FLOAT.itemsize
    return chunks, pos


def _binary_frame(buf: NDArray[np.uint8], pos: int, columns: tuple[str, ...]) -> tuple[DumpFrame, int]:
    """Decode the binary frame at ``pos``; return it and the offset of the next frame."""
    head, pos = _binary_header(buf, pos)
    if head.size_one != len(columns):
        raise FrameError(
            f"{head.size_one} values per atom in the file, but {len(columns)} column names given: {columns}"
        )
    chunks, pos = _binary_chunks(buf, pos, head.nchunk)
    n_values = sum(c.size for c in chunks)
    if n_values != head.natoms * head.size_one:
        raise FrameError(f"{n_values} values for natoms {head.natoms} x size_one {head.size_one}")
    data = np.concatenate(chunks) if chunks else np.empty(0)
    return DumpFrame(head.step, head.box_m, columns, data.reshape(head.natoms, head.size_one), head.tilt), pos


def read_binary_dump(path: StrPath, columns: Sequence[str]) -> list[DumpFrame]:
    """All frames of a LIGGGHTS 3.8 binary ``dump custom`` file (``*.bin``), in file order.

    The file holds no column names: ``columns`` are the attributes of the dump command, in order; their
    number must equal the file's values per atom (size_one). Chunks of several MPI ranks are
    concatenated in rank order. A truncated or corrupt file raises ValueError naming file, frame, step.
    """
    path = Path(path)
    columns = tuple(columns)
    size = path.stat().st_size
    if size == 0:
        return []
    buf = np.memmap(path, dtype=np.uint8, mode="r")
    frames: list[DumpFrame] = []
    pos = 0
    while pos < size:
        try:
            frame, pos = _binary_frame(buf, pos, columns)
        except FrameError as exc:
            raise ValueError(f"{frame_label(path, len(frames), _binary_step_at(buf, pos))}: {exc}") from None
        frames.append(frame)
    return frames


# ----------------------------------------------------------------------------------- several files
