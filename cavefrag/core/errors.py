"""How an error names a config value: one line, ``config key 'ore.a_pct' = nan: …``."""

from __future__ import annotations

from typing import Any


def key_value(key: str, value: Any) -> str:
    """``config key 'key' = value`` (the value left out for sections and lists)."""
    shown = "" if isinstance(value, dict | list) else f" = {value!r}"
    return f"config key '{key}'{shown}"


class ConfigError(ValueError):
    """A config value is missing, unknown, of the wrong type or out of range."""
