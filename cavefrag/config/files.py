"""A mine config's files: each read strictly, an overlay after its ``base`` chain, several merged in order.

Files are read by :mod:`cavefrag.core.yaml_strict` (UTF-8, no duplicate keys) and merged exactly as
Snakemake merges several ``--configfile`` (later file wins, mappings merged recursively, lists
replaced), except that an uncertain input's distribution is replaced whole.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cavefrag.core.errors import ConfigError
from cavefrag.core.yaml_strict import StrictYAMLError, read_yaml_strict

NO_CONFIGFILE = (
    "no config file given: pass --configfile config/config.yaml (or config/mines/<mine>.yaml, "
    "or a base file followed by overlays)"
)


def read_config_file(path: str | Path) -> dict[str, Any]:
    """One config file read strictly; its top level must be a mapping of sections."""
    try:
        raw = read_yaml_strict(path)
    except StrictYAMLError as exc:
        raise ConfigError(str(exc)) from exc
    if not isinstance(raw, dict):
        raise ConfigError(f"config {path} must be a mapping of sections, got {type(raw).__name__}")
    return raw


def merge_config_files(paths: Sequence[str | Path]) -> dict[str, Any]:
    """The files read strictly and merged in order as Snakemake merges several ``--configfile``
    (nested sections key by key, a later file wins, lists replaced), each after its ``base`` chain."""
    if not paths:
        raise ConfigError(NO_CONFIGFILE)
    merged: dict[str, Any] = {}
    for path in paths:
        merge_into(merged, _with_bases(Path(path), ()))
    return merged


WHOLE_ENTRIES = (("uncertainty", "inputs"),)
"""Mappings whose entries a later file replaces whole instead of merging key by key: an uncertain
input's distribution (a later ``{distribution: uniform, low, high}`` must not keep an earlier
``relative_sd``)."""


def merge_into(merged: dict[str, Any], overlay: Mapping[str, Any]) -> None:
    """Merge ``overlay`` into ``merged`` as Snakemake merges config files (mappings key by key, a later
    value wins, lists replaced), except that the entries of :data:`WHOLE_ENTRIES` are replaced whole."""
    _update_nested(merged, overlay)
    for path in WHOLE_ENTRIES:
        node: Any = overlay
        for part in path:
            node = node.get(part) if isinstance(node, Mapping) else None
        if isinstance(node, Mapping):
            target = merged
            for part in path:
                target = target[part]
            for key, value in node.items():
                target[key] = copy.deepcopy(value)


def _update_nested(config: Any, overlay: Mapping[str, Any]) -> dict[str, Any]:
    """``overlay`` merged into ``config`` in place, key by key: a mapping goes into the mapping under
    its key (a new one when there is none, or when the value there is not a mapping), anything else
    replaces the value (lists are not merged). The rule of Snakemake's ``update_config``, an empty
    overlay included (it leaves a non-mapping value as it is)."""
    for key, value in overlay.items():
        if not isinstance(config, Mapping):
            config = {}
        config[key] = _update_nested(config.get(key, {}), value) if isinstance(value, Mapping) else value
    return config


BASE_KEY = "base"
"""Top-level key of an overlay file: the path (relative to the overlay's own folder) of the file it
overlays. The base is read first and the overlay's keys merged on top; it may have a base itself."""


def _with_bases(path: Path, chain: tuple[Path, ...]) -> dict[str, Any]:
    raw = read_config_file(path)
    base = raw.pop(BASE_KEY, None)
    if base is None:
        return raw
    if not isinstance(base, str) or not base:
        raise ConfigError(f"config key '{BASE_KEY}' = {base!r} in {path}: must be the path of a config file")
    base_path = path.parent / base
    here = path.resolve()
    if base_path.resolve() in (*chain, here):
        raise ConfigError(f"config key '{BASE_KEY}' = {base!r} in {path}: the chain of bases loops back")
    if not base_path.is_file():
        raise ConfigError(
            f"config key '{BASE_KEY}' = {base!r} in {path}: no such file {base_path} "
            "(relative to the overlay's folder)"
        )
    merged = _with_bases(base_path, (*chain, here))
    merge_into(merged, raw)
    return merged
