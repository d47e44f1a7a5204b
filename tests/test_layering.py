"""The package's layers hold: imports go down or stay inside their own package, nothing imports in a
cycle, and the library never imports Snakemake (docs/architecture.md).

Every import counts, at module level and inside functions alike, read from the source with ``ast``
(nothing is imported). ``from package import submodule`` is an import of the submodule and of the
package, whose ``__init__`` it runs."""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "cavefrag"

LAYERS: tuple[tuple[str, ...], ...] = (
    ("core",),
    ("liggghts", "comminution"),
    ("shear_cell", "cave"),
    ("hybrid",),
    ("studies",),
    ("config", "charts"),
    ("validate", "configdoc"),
)
"""The first-level parts of ``cavefrag`` from the lowest layer up. A module may import its own part
and any part of a lower layer; parts of one layer do not import each other."""


def module_name(path: Path, package: Path = PACKAGE) -> str:
    """The dotted name of the module at ``path`` in the package tree rooted at ``package``."""
    parts = path.relative_to(package.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_names(
    path: Path, modules: frozenset[str] = frozenset(), package_root: Path = PACKAGE
) -> Iterator[tuple[int, str]]:
    """(line, dotted name) of every import in the file. ``from a.b import c`` gives a.b.c and a.b
    when a.b.c is one of ``modules`` (a submodule: importing it runs the package a.b, whose
    ``__init__`` may import the importer back), else a.b (a name defined there)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    own = module_name(path, package_root)
    package = own if path.name == "__init__.py" else own.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            for alias in node.names:
                name = f"{base}.{alias.name}"
                if name in modules:
                    yield node.lineno, name
                yield node.lineno, base


def package_graph(package: Path = PACKAGE) -> tuple[dict[str, Path], dict[str, dict[str, int]]]:
    """Modules of ``package`` (name → file) and their imports of each other (name → {imported: line});
    imports of the top package itself (empty ``__init__``) are left out."""
    modules = {module_name(p, package): p for p in sorted(package.rglob("*.py"))}
    edges: dict[str, dict[str, int]] = {}
    for name, path in modules.items():
        found = edges.setdefault(name, {})
        for line, target in imported_names(path, frozenset(modules), package):
            if target in modules and target not in (name, package.name):
                found.setdefault(target, line)
    return modules, edges


def part(module: str) -> str:
    """The first-level part of ``cavefrag`` a module belongs to (``cavefrag.cave.setup`` → cave)."""
    return module.split(".")[1]


def layer_of(name: str) -> int:
    for index, names in enumerate(LAYERS):
        if name in names:
            return index
    raise AssertionError(f"cavefrag.{name} is in no layer of LAYERS: add it where it belongs")


def test_every_part_has_a_layer() -> None:
    modules, _ = package_graph()
    for module in modules:
        if module != "cavefrag":
            layer_of(part(module))


def test_imports_go_down() -> None:
    modules, edges = package_graph()
    wrong = [
        f"{modules[a].relative_to(PACKAGE.parent)}:{line}: {a} imports {b} "
        f"({part(a)} is layer {layer_of(part(a))}, {part(b)} is layer {layer_of(part(b))})"
        for a, targets in edges.items()
        if a != "cavefrag"
        for b, line in targets.items()
        if part(a) != part(b) and layer_of(part(b)) >= layer_of(part(a))
    ]
    assert not wrong, "imports up or sideways:\n" + "\n".join(wrong)


def cycles(edges: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[list[str]] = []
    for root in edges:
        if root in index:
            continue
        work = [(root, iter(edges[root]))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(edges.get(child, {}))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_no_import_cycles() -> None:
    _, edges = package_graph()
    assert not cycles(edges), f"import cycles: {cycles(edges)}"


def test_cycle_finder_finds_a_cycle() -> None:
    """The check can fail: a → b → c → a and a self-contained d."""
    edges = {"a": {"b": 1}, "b": {"c": 1}, "c": {"a": 1}, "d": {}}
    assert cycles(edges) == [["a", "b", "c"]]


def plant_package(root: Path, validation_imports: str) -> Path:
    """A package ``top`` whose subpackage ``config`` imports ``config.validation`` in its ``__init__``
    (as cavefrag.config does), ``validation`` importing its structure checks by ``validation_imports``."""
    config = root / "top" / "config"
    config.mkdir(parents=True)
    (root / "top" / "__init__.py").write_text("")
    (config / "__init__.py").write_text("from top.config.validation import validate\n")
    (config / "structure.py").write_text("def check(x):\n    return x\n")
    (config / "validation.py").write_text(f"{validation_imports}\n\n\ndef validate(x):\n    return x\n")
    return root / "top"


def test_from_package_import_submodule_is_an_edge_to_the_package(tmp_path: Path) -> None:
    """The check can fail: ``from top.config import structure`` in top.config.validation runs
    top/config/__init__.py, which imports validation back (a package ↔ submodule cycle)."""
    _, edges = package_graph(plant_package(tmp_path, "from top.config import structure"))
    assert edges["top.config.validation"] == {"top.config.structure": 1, "top.config": 1}
    assert cycles(edges) == [["top.config", "top.config.validation"]]


def test_importing_from_the_defining_submodule_makes_no_cycle(tmp_path: Path) -> None:
    _, edges = package_graph(plant_package(tmp_path, "from top.config.structure import check"))
    assert edges["top.config.validation"] == {"top.config.structure": 1}
    assert not cycles(edges)


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_library_does_not_import_snakemake(path: Path) -> None:
    found = [line for line, name in imported_names(path) if name.split(".")[0] == "snakemake"]
    assert not found, f"{path.relative_to(PACKAGE.parent)}:{found[0]} imports snakemake"
