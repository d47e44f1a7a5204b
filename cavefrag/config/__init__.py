"""Load and validate a mine config: a thin loader over the domains' own checks.

The JSON Schema in ``workflow/schemas/config.schema.yaml`` is the one description of the config
(types, units, ranges, defaults). :func:`load_config` (files) and :func:`validate_workflow_config`
(Snakemake's ``config``, from ``workflow/rules/common.smk``) run the same steps: the files are read
and merged (:mod:`cavefrag.config.files`), the workflow's ``--config`` overrides go on top, and the
result is validated (:mod:`cavefrag.config.validation`: shape, schema, defaults, then each domain's
``checks`` in the order of :mod:`cavefrag.config.semantics`). Every error is a
:class:`~cavefrag.core.errors.ConfigError` with one line naming the key and the value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from cavefrag.config.files import BASE_KEY, NO_CONFIGFILE, merge_config_files, merge_into, read_config_file
from cavefrag.config.validation import validate_config, validate_in_place
from cavefrag.core.errors import ConfigError


def load_config(*paths: str | Path) -> dict[str, Any]:
    """Read one or more YAML config files (each after its ``base`` chain; merged in order, later
    wins), validate, fill defaults."""
    return validate_config(merge_config_files(paths))


def validate_workflow_config(
    config: dict[str, Any], configfiles: Sequence[str | Path], overrides: Mapping[str, Any] | None = None
) -> None:
    """Make Snakemake's ``config`` exactly what :func:`load_config` gives for the same files, plus
    ``--config`` overrides; call from ``common.smk`` as
    ``validate_workflow_config(config, workflow.configfiles, workflow.config_settings.config)``.

    The files are re-read strictly (Snakemake's own reader keeps the last of two equal keys and
    knows no ``base``), merged, overridden, validated and written into ``config`` in place, defaults
    filled. Raises :class:`ConfigError` with the one-line message of :func:`load_config`.
    """
    merged = merge_config_files(configfiles)
    merge_into(merged, dict(overrides or {}))
    config.clear()
    config.update(merged)
    validate_in_place(config)


__all__ = [
    "BASE_KEY",
    "NO_CONFIGFILE",
    "ConfigError",
    "load_config",
    "merge_config_files",
    "read_config_file",
    "validate_config",
    "validate_workflow_config",
]
