"""Helpers shared by test files live in plain modules (docs/architecture.md §4): no module under
``tests/`` imports from a test module (``test_*.py``) or from a ``conftest.py``.

A test module imported by another one is collected twice over its helpers' imports and ties the tests
of one module to the file layout of another; a conftest is pytest's, loaded by it, not a module to
import from. What counts as such an import, read with :mod:`ast` (nothing is imported):

* ``from tests.cave.test_kinematics import packing`` and ``import tests.test_workflow``;
* ``from tests.cave import test_kinematics`` (a test module imported as a name of its package);
* the relative forms, ``from .test_kinematics import packing``, ``from . import conftest``,
  ``from ..conftest import x``, resolved against the importing module's package.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent


def is_test_or_conftest(module: str) -> bool:
    """Whether the dotted ``module`` names a test module (last part ``test_*``) or a conftest."""
    last = module.rsplit(".", 1)[-1]
    return last.startswith("test_") or last == "conftest"


def absolute(node: ast.ImportFrom, package: list[str]) -> str:
    """The module a ``from … import`` reads, a relative one resolved against ``package``'s parts."""
    if node.level == 0:
        return node.module or ""
    base = package[: len(package) - (node.level - 1)] if node.level - 1 <= len(package) else []
    return ".".join([*base, *([node.module] if node.module else [])])


def forbidden_imports(source: str, module: str, is_package: bool = False) -> list[tuple[int, str]]:
    """``(line, imported module)`` of each import in ``source`` from a test module or a conftest;
    ``module`` is the dotted name of the file holding ``source`` (``tests.cave.test_histories``),
    ``is_package`` whether that file is a package's ``__init__.py``."""
    parts = module.split(".")
    package = parts if is_package else parts[:-1]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names if is_test_or_conftest(alias.name)]
        elif isinstance(node, ast.ImportFrom):
            source_module = absolute(node, package)
            if is_test_or_conftest(source_module):
                found.append((node.lineno, source_module))
            else:  # ``from tests.cave import test_kinematics``: a submodule imported as a name
                found += [
                    (node.lineno, f"{source_module}.{alias.name}".lstrip("."))
                    for alias in node.names
                    if is_test_or_conftest(alias.name)
                ]
    return found


def offenders(tests: Path) -> list[str]:
    """``path:line: module`` of every such import in the ``.py`` files below ``tests``."""
    lines = []
    for path in sorted(tests.rglob("*.py")):
        relative = path.relative_to(tests.parent).with_suffix("")
        is_package = relative.name == "__init__"
        module = ".".join(relative.parent.parts if is_package else relative.parts)
        for line, imported in forbidden_imports(path.read_text(encoding="utf-8"), module, is_package):
            lines.append(f"{path.relative_to(tests.parent)}:{line}: {imported}")
    return lines


def test_no_module_of_the_tests_imports_from_a_test_module_or_a_conftest() -> None:
    assert len(list(TESTS.rglob("test_*.py"))) > 50  # the scan reads the real tree
    found = offenders(TESTS)
    assert not found, "imports from a test module or a conftest (move the helper to a plain module):\n" + (
        "\n".join(found)
    )


@pytest.mark.parametrize(
    ("source", "imported"),
    [
        ("from tests.cave.test_kinematics import packing", "tests.cave.test_kinematics"),
        ("from tests.conftest import example_t_family", "tests.conftest"),
        ("import tests.test_workflow", "tests.test_workflow"),
        ("import numpy, tests.cave.conftest as c", "tests.cave.conftest"),
        ("from tests.cave import test_kinematics", "tests.cave.test_kinematics"),
        ("from tests import conftest", "tests.conftest"),
        ("from .test_kinematics import packing", "tests.cave.test_kinematics"),
        ("from . import affine_packings, test_kinematics", "tests.cave.test_kinematics"),
        ("from . import conftest", "tests.cave.conftest"),
        ("from ..conftest import example_t_family", "tests.conftest"),
        ("from ..test_workflow import CI", "tests.test_workflow"),
    ],
)
def test_each_form_of_an_import_from_a_test_module_or_a_conftest_is_found(source: str, imported: str) -> None:
    """The check can fail: each form, written on line 3 of ``tests/cave/test_histories.py``, is named;
    an import inside a function counts too."""
    module = "tests.cave.test_histories"
    assert forbidden_imports(f'"""Doc."""\n\n{source}\n', module) == [(3, imported)]
    assert forbidden_imports(f"def f():\n    {source}\n", module) == [(2, imported)]


@pytest.mark.parametrize(
    "source",
    [
        "from tests.cave.affine_packings import packing",
        "from tests.stability_cases import NO_DECAY",
        "from .sheared_samples import accumulate",
        "from . import affine_packings",
        "import pytest",
        "from numpy.testing import assert_allclose",
        "from cavefrag.core import checks",
        "from tests.cave.testing_boxes import box",  # ``testing_*`` is not ``test_*``
    ],
)
def test_imports_from_plain_modules_pass(source: str) -> None:
    assert forbidden_imports(source, "tests.cave.test_histories") == []


def test_relative_imports_of_a_package_init_resolve_in_that_package() -> None:
    found = forbidden_imports("from .test_x import y", "tests.cave", is_package=True)
    assert found == [(1, "tests.cave.test_x")]


def test_the_scan_names_each_offending_file_and_line(tmp_path: Path) -> None:
    """A planted tree: a helper importing from a conftest, a test module from a test module, a clean one."""
    tests = tmp_path / "tests"
    (tests / "cave").mkdir(parents=True)
    (tests / "__init__.py").write_text("")
    (tests / "conftest.py").write_text("def helper():\n    return 1\n")
    (tests / "helpers.py").write_text('"""A helper."""\n\nfrom tests.conftest import helper\n')
    (tests / "cave" / "__init__.py").write_text("")
    (tests / "cave" / "test_a.py").write_text("X = 1\n")
    (tests / "cave" / "test_b.py").write_text("import pytest\nfrom .test_a import X\n")
    (tests / "cave" / "test_c.py").write_text("from tests.helpers import helper\n")
    assert offenders(tests) == [
        "tests/cave/test_b.py:2: tests.cave.test_a",
        "tests/helpers.py:3: tests.conftest",
    ]
