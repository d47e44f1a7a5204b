"""The key of a DEM run: a short hash of exactly the config values its rule receives."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any


def config_hash(values: Mapping[str, Any]) -> str:
    """Short SHA-256 (12 hex digits) of a JSON-serialisable mapping of config values, key order ignored.

    DEM results are keyed by the hash of exactly the values their rules receive as params (e.g.
    :func:`cavefrag.shear_cell.setup.dem_params`), so an edit outside them never re-runs LIGGGHTS.
    """
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:12]
