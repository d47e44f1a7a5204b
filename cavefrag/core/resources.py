"""Where the repository's non-Python files are: the config schema and the LIGGGHTS deck templates.

They live at the top of the repository (``workflow/schemas/``, ``liggghts_inputs/``), beside the
Snakefile that also reads them, so cavefrag works from an *editable* install of its repository
(``pip install -e .``, which ``make`` does). A plain wheel install has no repository around it;
then the first use fails with a message saying so instead of a bare file-not-found.
"""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
SCHEMA_PATH = REPO_ROOT / "workflow" / "schemas" / "config.schema.yaml"
TEMPLATE_DIR = REPO_ROOT / "liggghts_inputs"


def repository_file(path: Path) -> Path:
    """``path`` if it exists, else a FileNotFoundError explaining the editable-install requirement."""
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} not found: cavefrag reads its schema and deck templates from its repository; "
            "install it editable from a checkout (`pip install -e .` or `make setup`)"
        )
    return path
