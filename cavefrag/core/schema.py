"""The config JSON Schema (``workflow/schemas/config.schema.yaml``): the one description of the config."""

from __future__ import annotations

import copy
from functools import lru_cache
from typing import Any

import yaml

from cavefrag.core.resources import SCHEMA_PATH, repository_file

# libyaml's parser when PyYAML was built with it (about 10x faster on the 1 000-node schema).
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@lru_cache(maxsize=4)
def _parsed(text: str) -> dict[str, Any]:
    return yaml.load(text, Loader=_SAFE_LOADER)


def load_schema() -> dict[str, Any]:
    """The config JSON Schema as a dict: a fresh copy per call, parsed once per schema text."""
    return copy.deepcopy(_parsed(repository_file(SCHEMA_PATH).read_text()))
