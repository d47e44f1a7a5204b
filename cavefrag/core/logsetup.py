"""Logging set-up for workflow scripts: everything to the rule's log file, with timestamps; progress
lines (:mod:`cavefrag.core.progress`) and warnings also to standard error, i.e. the Snakemake output."""

from __future__ import annotations

import logging
import sys
from pathlib import Path

PROGRESS_LOGGER = "cavefrag.core.progress"


class _ProgressOrWarning(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return record.name == PROGRESS_LOGGER or record.levelno >= logging.WARNING


def log_to(path: str | Path) -> logging.Logger:
    """Send INFO and above to ``path`` (created with its folder) and return the package logger."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    logging.basicConfig(
        filename=str(path),
        level=logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        force=True,
    )
    logging.captureWarnings(True)
    screen = logging.StreamHandler(sys.stderr)
    screen.setFormatter(logging.Formatter("%(asctime)s %(message)s", datefmt="%H:%M:%S"))
    screen.addFilter(_ProgressOrWarning())
    logging.getLogger().addHandler(screen)
    return logging.getLogger("cavefrag")
