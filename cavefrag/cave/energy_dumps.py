"""What the cave draw deck dumps for the energy budget (:mod:`cavefrag.cave.energy`): one place for the
columns the deck writes and the reader expects (part of the deck's fingerprint)."""

from __future__ import annotations

ATOM_COLUMNS = ("id", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz",
                "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz")  # fmt: skip
"""Columns of the binary energy atom dump (a binary dump has no header: written from this tuple)."""
PAIR_KEYWORDS = ("id", "history", "delta")
"""``compute pair/gran/local`` keywords: columns id1, id2, ghost flag, history (3), δ."""
PAIR_COLUMNS = 7
WALL_KEYWORDS = ("pos", "id", "history", "delta")
"""``compute wall/gran/local`` keywords: contact point (3), atom position (3), mesh, triangle, atom
id, history (3), δ."""
WALL_COLUMNS = 13
ENERGY_FILES = {
    "energy_atoms_dump": "energy/atoms_*.bin",
    "energy_pairs_dump": "energy/pairs_*.txt",
    "energy_walls_dump": "energy/walls_*.txt",
}


def energy_columns(prefix: str, count: int) -> tuple[str, ...]:
    """The ``c_<prefix>[k]`` columns of a local compute with ``count`` values."""
    return tuple(f"c_{prefix}[{k}]" for k in range(1, count + 1))
