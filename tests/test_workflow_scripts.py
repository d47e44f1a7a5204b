"""The workflow scripts stay thin (docs/architecture.md §1): each reads ``snakemake.input``/``output``/
``params``/``threads``/``resources``/``log`` and calls one or two package functions, so it fits in
:data:`MAX_LINES` lines; the logic lives in ``cavefrag`` where it is unit-tested."""

from __future__ import annotations

from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "workflow" / "scripts"
MAX_LINES = 40


def lines(path: Path) -> int:
    return len(path.read_text(encoding="utf-8").splitlines())


def scripts() -> list[Path]:
    return sorted(SCRIPTS.glob("*.py"))


def test_there_are_scripts() -> None:
    assert len(scripts()) > 10


@pytest.mark.parametrize("path", scripts(), ids=lambda p: p.name)
def test_a_workflow_script_is_thin(path: Path) -> None:
    assert lines(path) <= MAX_LINES, (
        f"workflow/scripts/{path.name} has {lines(path)} lines (at most {MAX_LINES}): move its logic into "
        "a package function that takes the rule's files, params and a logger"
    )
