"""The config JSON Schema (``workflow/schemas/config.schema.yaml``): the one description of the config."""

from __future__ import annotations

from typing import Any

import yaml

from cavefrag.core.resources import SCHEMA_PATH, repository_file


def load_schema() -> dict[str, Any]:
    """The config JSON Schema as a dict."""
    return yaml.safe_load(repository_file(SCHEMA_PATH).read_text())
