"""The workflow scripts stay thin (docs/architecture.md §1): each reads ``snakemake.input``/``output``/
``params``/``threads``/``resources``/``log`` and calls one or two package functions, so it fits in
:data:`MAX_LINES` lines; the logic lives in ``cavefrag`` where it is unit-tested."""

from __future__ import annotations

from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "workflow" / "scripts"
MAX_LINES = 40
KNOWN_LONG = {
    "attrition_fits.py",
    "cave_hybrid.py",
    "cave_nominal.py",
    "cave_to_mill.py",
    "shear_run.py",
    "speed_accuracy_comminution.py",
    "speed_accuracy_shear.py",
    "uncertainty.py",
    "xi_backanalysis.py",
}
"""Scripts still over :data:`MAX_LINES`, being thinned on another branch: empty this set as they land
(the test below fails for a name here that is no longer over the limit, so the set cannot go stale)."""


def lines(path: Path) -> int:
    return len(path.read_text(encoding="utf-8").splitlines())


def scripts() -> list[Path]:
    return sorted(SCRIPTS.glob("*.py"))


def test_there_are_scripts() -> None:
    assert len(scripts()) > 10


@pytest.mark.parametrize("path", scripts(), ids=lambda p: p.name)
def test_a_workflow_script_is_thin(path: Path) -> None:
    if path.name in KNOWN_LONG:
        pytest.skip(f"{path.name} is in KNOWN_LONG")
    assert lines(path) <= MAX_LINES, (
        f"workflow/scripts/{path.name} has {lines(path)} lines (at most {MAX_LINES}): move its logic into "
        "a package function that takes the rule's files, params and a logger"
    )


def test_known_long_scripts_are_really_long() -> None:
    """Every name in KNOWN_LONG is a script that exists and is over the limit (else drop it from the set)."""
    names = {path.name: lines(path) for path in scripts()}
    stale = sorted(name for name in KNOWN_LONG if names.get(name, 0) <= MAX_LINES)
    assert not stale, f"remove {stale} from KNOWN_LONG: missing or now at most {MAX_LINES} lines"
