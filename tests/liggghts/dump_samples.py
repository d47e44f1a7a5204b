"""Dumps for the tests of the dump readers (``test_dumps.py``, ``test_dump_iterators.py``): a real LIGGGHTS
3.8 run of tests/liggghts/data/liggghts/in.dumps on 1 or more MPI ranks, the frame offsets of a text
dump, and synthetic frames in the binary dump layout.
"""

from __future__ import annotations

import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

DECK = Path(__file__).parent / "data" / "liggghts" / "in.dumps"
"""The deck: ~600 spheres fall onto a frozen layer, the top of the column is deleted between two runs,
and the same atoms are dumped as text, binary, per-rank and per-step files, plus a ``dump local``."""
ATOM_COLUMNS = ("id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz")
"""The columns of the deck's atom dumps, in order (the binary files name none)."""


def liggghts_command(nprocs: int) -> list[str]:
    """The command that runs :data:`DECK` in the working directory on ``nprocs`` MPI ranks."""
    # "-screen none" would crash LIGGGHTS 3.8: fix insert/pack prints to the screen (Region::reset_random)
    command = ["liggghts", "-in", str(DECK), "-log", "log.txt", "-echo", "none", "-screen", "screen.txt"]
    if nprocs == 1:
        return command
    return ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs), *command]


def run_dumps_deck(nprocs: int, workdir: Path) -> Path:
    """Run :data:`DECK` in ``workdir`` on ``nprocs`` ranks (about a second) and return its ``post``
    directory of dumps; the calling test is skipped where LIGGGHTS (or, for several ranks, mpirun) is
    not installed."""
    if shutil.which("liggghts") is None:
        pytest.skip("liggghts not installed")
    if nprocs > 1 and shutil.which("mpirun") is None:
        pytest.skip("mpirun not installed")
    (workdir / "post").mkdir()
    subprocess.run(liggghts_command(nprocs), cwd=workdir, check=True, timeout=120, capture_output=True)
    return workdir / "post"


def frame_offsets(content: bytes) -> list[int]:
    """Byte offsets of the ``ITEM: TIMESTEP`` lines of a text dump."""
    offsets, pos = [], content.find(b"ITEM: TIMESTEP")
    while pos >= 0:
        offsets.append(pos)
        pos = content.find(b"ITEM: TIMESTEP", pos + 1)
    return offsets


def binary_frame(
    step: int, data: np.ndarray, nchunk: int = 1, tilt: tuple[float, ...] | None = None
) -> bytes:
    """One frame in the LIGGGHTS 3.8 binary dump custom layout, rows split into ``nchunk`` chunks."""
    head = struct.pack("<qqi6i6d", step, data.shape[0], tilt is not None, 0, 0, 0, 0, 1, 1, 0, 1, 0, 2, 0, 3)
    if tilt is not None:
        head += struct.pack("<3d", *tilt)
    head += struct.pack("<ii", data.shape[1], nchunk)
    chunks = np.array_split(data, nchunk)
    return head + b"".join(struct.pack("<i", c.size) + c.astype("<f8").tobytes() for c in chunks)
