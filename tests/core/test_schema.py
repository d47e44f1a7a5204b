"""The schema loader: parsed once, handed out as a fresh copy, the same dict as PyYAML's Python parser."""

from __future__ import annotations

import yaml

from cavefrag.core.resources import SCHEMA_PATH, repository_file
from cavefrag.core.schema import load_schema


def test_the_schema_equals_the_pure_python_parse() -> None:
    text = repository_file(SCHEMA_PATH).read_text()
    assert load_schema() == yaml.load(text, Loader=yaml.SafeLoader)


def test_a_caller_that_edits_its_schema_does_not_change_the_next_callers() -> None:
    first = load_schema()
    first["properties"]["cave"]["properties"].clear()
    first["planted"] = True
    second = load_schema()
    assert "planted" not in second
    assert second["properties"]["cave"]["properties"]
