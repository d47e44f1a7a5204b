"""A vertical x–z section through the first row of drawpoints, for the sector charts (m)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray


def section_y_m(geometry: Mapping[str, Any]) -> float:
    """The section plane: through the centres of the first row of drawpoints."""
    return 0.5 * float(geometry["spacing_y_m"])


def section_rows(positions_m: NDArray[np.float64], geometry: Mapping[str, Any]) -> NDArray[np.bool_]:
    """Elements whose centres lie within one element radius of the section plane."""
    return np.abs(positions_m[:, 1] - section_y_m(geometry)) <= float(geometry["element_radius_m"])


def floor_section(geometry: Mapping[str, Any]) -> NDArray[np.float64]:
    """(n, 2) polyline (x, z) of the drawbell floor in the section: apex pillar tops, slopes, openings."""
    sx, depth = float(geometry["spacing_x_m"]), float(geometry["drawbell_depth_m"])
    half, margin = 0.5 * float(geometry["opening_m"]), float(geometry["pillar_margin_m"])
    points = []
    for i in range(int(geometry["drawpoints_x"])):
        x0, cx = i * sx, (i + 0.5) * sx
        points += [(x0, depth), (x0 + margin, depth), (cx - half, 0.0), (cx + half, 0.0),
                   (x0 + sx - margin, depth), (x0 + sx, depth)]  # fmt: skip
    return np.array(points)
