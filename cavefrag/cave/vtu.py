"""Sector elements as a VTU point cloud for ParaView (one "vertex" cell per element), written with meshio.

Each element is one point at its centre (m); every point-data array is stored as float64, scalar
(n,) or vector (n, 3), next to ``radius_m`` (use ParaView's Glyph filter, "Scale Array" =
``radius_m``, scale factor 2, to see spheres of the true diameter). The file is written atomically:
a temporary file in the same folder, then ``os.replace``.
"""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Mapping
from pathlib import Path

import meshio
import numpy as np
from numpy.typing import ArrayLike, NDArray

RADIUS_NAME = "radius_m"
NAME_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
"""A point-data name: a plain ASCII identifier (ParaView, VTK and Python all take it as is)."""

__all__ = ["RADIUS_NAME", "write_elements_vtu"]


def _float_array(name: str, values: ArrayLike) -> NDArray[np.float64]:
    raw = np.asarray(values)
    if raw.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be real numbers, got dtype {raw.dtype}")
    array = np.ascontiguousarray(raw, dtype=np.float64)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains non-finite values (NaN or inf)")
    return array


def write_elements_vtu(
    path: str | Path,
    positions_m: ArrayLike,
    radius_m: ArrayLike,
    point_data: Mapping[str, ArrayLike],
) -> Path:
    """Write the elements to ``path`` (.vtu) as points with ``point_data`` and ``radius_m``; return the path.

    ``positions_m`` is (n, 3) with n ≥ 1, ``radius_m`` (n,) > 0, each ``point_data`` array (n,) or
    (n, 3), all finite; names are plain identifiers and may not be ``radius_m``. The parent folder
    is created. Raises ``ValueError`` naming the offending argument or array.
    """
    points = _float_array("positions_m", positions_m)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"positions_m must have shape (n, 3), got {points.shape}")
    n = points.shape[0]
    if n == 0:
        raise ValueError("positions_m is empty: no elements to write")
    radius = _float_array("radius_m", radius_m)
    if radius.shape != (n,):
        raise ValueError(f"radius_m must have shape ({n},) (one per element), got {radius.shape}")
    if np.any(radius <= 0.0):
        raise ValueError(f"radius_m must be > 0 m, got minimum {float(radius.min())!r}")
    if not isinstance(point_data, Mapping):
        raise ValueError(f"point_data must be a mapping of name to array, got {type(point_data).__name__}")

    data: dict[str, NDArray[np.float64]] = {}
    for name, values in point_data.items():
        if not isinstance(name, str) or NAME_PATTERN.fullmatch(name) is None:
            raise ValueError(f"point_data name {name!r} must be a plain identifier ([A-Za-z_][A-Za-z0-9_]*)")
        if name == RADIUS_NAME:
            raise ValueError(f"point_data name {name!r} is reserved (the radius is written from radius_m)")
        array = _float_array(f"point_data[{name!r}]", values)
        if array.shape not in ((n,), (n, 3)):
            raise ValueError(f"point_data[{name!r}] must have shape ({n},) or ({n}, 3), got {array.shape}")
        data[name] = array
    data[RADIUS_NAME] = radius

    mesh = meshio.Mesh(
        points,
        [("vertex", np.arange(n, dtype=np.int64).reshape(n, 1))],
        point_data=data,
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        meshio.write(tmp, mesh, file_format="vtu")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
