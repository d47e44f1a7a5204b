"""Small modules with one job (docs/design.md, docs/architecture.md): no module of the library, and no
script or module of ``benchmarks/``, is longer than :data:`MAX_LINES` lines; split a longer one along its
seams (a benchmark into plain modules next to it, imported as siblings)."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "cavefrag"
BENCHMARKS = ROOT / "benchmarks"

MAX_LINES = 350
"""The most lines a module of ``cavefrag`` or a ``.py`` file of ``benchmarks/`` may have."""


def line_count(text: str) -> int:
    """Lines of ``text`` as an editor numbers them (a last line without a newline counts too)."""
    return len(text.splitlines())


def too_long(package: Path, limit: int = MAX_LINES) -> list[str]:
    """``path: N lines`` of every ``.py`` below ``package`` longer than ``limit`` lines."""
    return [
        f"{path.relative_to(package.parent)}: {count} lines"
        for path in sorted(package.rglob("*.py"))
        if (count := line_count(path.read_text())) > limit
    ]


def test_no_module_is_longer_than_the_limit() -> None:
    offenders = too_long(PACKAGE)
    assert not offenders, f"modules longer than {MAX_LINES} lines:\n" + "\n".join(offenders)


def test_no_benchmark_is_longer_than_the_limit() -> None:
    assert len(list(BENCHMARKS.glob("*.py"))) > 10  # the check reads the real folder
    offenders = too_long(BENCHMARKS)
    assert not offenders, f"benchmark files longer than {MAX_LINES} lines:\n" + "\n".join(offenders)


@pytest.mark.parametrize(
    ("text", "count"), [("", 0), ("a\n", 1), ("a", 1), ("a\nb", 2), ("a\n\n\nb\n", 4), ("x\n" * 351, 351)]
)
def test_line_count(text: str, count: int) -> None:
    assert line_count(text) == count


def test_the_check_names_each_offender_with_its_count(tmp_path: Path) -> None:
    """The check can fail: a planted package with one module over the limit, one at it."""
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "at_limit.py").write_text("x = 1\n" * MAX_LINES)
    (package / "sub" / "long.py").write_text("x = 1\n" * (MAX_LINES + 1))
    assert too_long(package) == [f"pkg/sub/long.py: {MAX_LINES + 1} lines"]
