"""Reader for ``fix ave/time … file`` output of LIGGGHTS."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray


def read_ave_time(path: str | Path) -> NDArray[np.float64]:
    """Rows of a ``fix ave/time … file`` output (first column the step)."""
    rows = [line.split() for line in Path(path).read_text().splitlines() if line and not line.startswith("#")]
    return np.array(rows, dtype=float).reshape(len(rows), -1)
