"""One dump snapshot (:class:`DumpFrame`) and what the text and binary readers share."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

StrPath = str | PathLike[str]


BINARY_SUFFIX = ".bin"


def _readonly(values: ArrayLike) -> NDArray[np.float64]:
    """A read-only float64 view of ``values`` (the caller's array keeps its flags)."""
    view = np.asarray(values, dtype=np.float64).view()
    view.flags.writeable = False
    return view


@dataclass(frozen=True, eq=False)
class DumpFrame:
    """One snapshot of a dump: step, box ``(3, 2)`` (lo, hi per axis), column names, data ``(n, k)``.

    ``tilt`` holds the triclinic tilt factors ``(xy, xz, yz)``; ``None`` for an orthogonal box (then
    ``box_m`` is the box, otherwise it is the bounding box, as LIGGGHTS writes it). Arrays are read-only.
    """

    step: int
    box_m: NDArray[np.float64]
    columns: tuple[str, ...]
    data: NDArray[np.float64]
    tilt: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        columns = tuple(str(c) for c in self.columns)
        box = _readonly(self.box_m)
        data = _readonly(self.data)
        if box.shape != (3, 2):
            raise ValueError(f"step {self.step}: box must have shape (3, 2), got {box.shape}")
        if len(set(columns)) != len(columns):
            duplicated = sorted(c for c, n in Counter(columns).items() if n > 1)
            raise ValueError(f"step {self.step}: duplicated column names {duplicated}")
        if data.ndim != 2 or data.shape[1] != len(columns):
            raise ValueError(
                f"step {self.step}: data of shape {data.shape} does not match {len(columns)} columns"
            )
        object.__setattr__(self, "step", int(self.step))
        object.__setattr__(self, "columns", columns)
        object.__setattr__(self, "box_m", box)
        object.__setattr__(self, "data", data)
        if self.tilt is not None:
            tilt = _readonly(self.tilt)
            if tilt.shape != (3,):
                raise ValueError(f"step {self.step}: tilt must have shape (3,), got {tilt.shape}")
            object.__setattr__(self, "tilt", tilt)

    @property
    def n_rows(self) -> int:
        """Number of rows (atoms or local entries) in this frame."""
        return int(self.data.shape[0])

    def _index(self, name: str) -> int:
        try:
            return self.columns.index(name)
        except ValueError:
            raise ValueError(
                f"step {self.step}: no column {name!r}; available columns: {', '.join(self.columns)}"
            ) from None

    def column(self, name: str) -> NDArray[np.float64]:
        """The values of column ``name``, shape ``(n_rows,)``."""
        return self.data[:, self._index(name)]

    def columns_of(self, *names: str) -> NDArray[np.float64]:
        """The values of several columns, shape ``(n_rows, len(names))``, in the order asked for."""
        return self.data[:, [self._index(name) for name in names]]


class FrameError(Exception):
    """A problem in one frame; turned into a ValueError naming file, frame and step."""


def frame_label(path: Path, index: int, step: int | None) -> str:
    return f"{path}: frame {index} (step {'unknown' if step is None else step})"
