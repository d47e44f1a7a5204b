"""Every reference from the code and the docs to a page of the repository resolves.

Pure Python and fast (no LIGGGHTS, no Snakemake). Each check lists every broken reference as
``file:line: reference``. What counts as a repository reference:

* a path ``docs/<name>.md``, ``docs/figures/<file>``, ``config/README.md``, ``README.md`` or
  ``benchmarks/results/<file>`` written anywhere in the code, the tests, the benchmarks, the docs or
  the configs: the file exists;
* a section ``docs/<name>.md §N``: that page has a heading ``## N.`` (or ``### N.``); a named section
  (``docs/cave.md §Contacts``) is a heading or a bold paragraph lead of that page holding the word;
* a relative markdown link or image in ``README.md`` and ``docs/*.md``: its target exists.

Paper citations ("paper §4.1", "eq. (3)") name no file and are not checked. The design document is
cited by its path only; the old bare form (the word in capitals, then the section sign) is refused.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

THIS_FILE = Path(__file__).resolve()
REPO = THIS_FILE.parents[1]
SCANNED_DIRS = ("cavefrag", "workflow", "tests", "benchmarks", "docs", "config")
SCANNED_FILES = ("README.md", "Snakefile", "Makefile")
TEXT_SUFFIXES = {".py", ".smk", ".md", ".yaml", ".yml", ".rst", ".toml", ".txt", ".in", ".cfg", ".sh"}
README_MAX_LINES = 150

_START = r"(?<![\w/.-])"  # a path starts here, not inside a longer path (``results/x/docs/...``)
PATH_PATTERNS = (
    re.compile(_START + r"docs/[\w.-]+\.md"),
    re.compile(_START + r"docs/figures/[\w.-]+\.(?:png|svg|jpg|gif)"),
    re.compile(_START + r"config/README\.md"),
    re.compile(_START + r"README\.md"),
    re.compile(_START + r"benchmarks/results/[\w./-]*"),
)
SECTION = re.compile(_START + r"(docs/[\w.-]+\.md) ?§ ?(\d+[a-z]?|[A-Z][\w-]+)")  # §6, §3b, §Contacts
BARE_DESIGN = re.compile(r"\bDESIGN ?§")
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def scanned_files() -> list[Path]:
    files = [REPO / name for name in SCANNED_FILES if (REPO / name).is_file()]
    for folder in SCANNED_DIRS:
        for path in sorted((REPO / folder).rglob("*")):
            parts = set(path.relative_to(REPO).parts)
            if path == THIS_FILE:
                continue  # its probe holds broken references on purpose
            if path.is_file() and path.suffix in TEXT_SUFFIXES and not parts & {"__pycache__", ".snakemake"}:
                files.append(path)
    return files


def numbered_lines(path: Path) -> list[tuple[int, str]]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return []
    return list(enumerate(text.splitlines(), start=1))


def where(path: Path, line_no: int) -> str:
    name = path.relative_to(REPO) if path.is_relative_to(REPO) else path.name
    return f"{name}:{line_no}"


def markdown_pages() -> list[Path]:
    return [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]


def broken_paths(files: list[Path]) -> list[str]:
    broken = []
    for path in files:
        for line_no, line in numbered_lines(path):
            for pattern in PATH_PATTERNS:
                for match in pattern.finditer(line):
                    ref = match.group(0).rstrip(".")
                    if line[match.end() : match.end() + 1] in ("{", "<", "*"):
                        continue  # a template (``benchmarks/results/{name}.csv``), not a file
                    target = REPO / ref
                    # ``--out benchmarks/results/x`` names the stem of the files it writes
                    if not (target.exists() or any(target.parent.glob(target.name + ".*"))):
                        broken.append(f"{where(path, line_no)}: {ref} does not exist")
    return broken


@cache
def page_lines(page: Path) -> tuple[str, ...]:
    return tuple(page.read_text(encoding="utf-8").splitlines())


def section_exists(page: Path, section: str) -> bool:
    lines = page_lines(page)
    if section[0].isdigit():
        heading = re.compile(rf"^#{{2,3}} {re.escape(section)}\.(\s|$)")
        return any(heading.match(line) for line in lines)
    word = re.compile(rf"\b{re.escape(section)}\b")
    return any(
        (line.startswith("#") or line.lstrip("- ").startswith("**")) and word.search(line) for line in lines
    )


def broken_sections(files: list[Path]) -> list[str]:
    broken = []
    for path in files:
        for line_no, line in numbered_lines(path):
            for match in SECTION.finditer(line):
                page, section = REPO / match.group(1), match.group(2)
                if not page.is_file():
                    broken.append(
                        f"{where(path, line_no)}: {match.group(0)}: {match.group(1)} does not exist"
                    )
                elif not section_exists(page, section):
                    broken.append(
                        f"{where(path, line_no)}: {match.group(0)}: no section {section} in {match.group(1)}"
                    )
    return broken


def bare_design_citations(files: list[Path]) -> list[str]:
    return [
        f"{where(path, line_no)}: {line.strip()} (cite docs/design.md §N)"
        for path in files
        for line_no, line in numbered_lines(path)
        if BARE_DESIGN.search(line)
    ]


def broken_links(pages: list[Path]) -> list[str]:
    broken = []
    for page in pages:
        in_code = False
        for line_no, line in numbered_lines(page):
            if line.lstrip().startswith("```"):
                in_code = not in_code
                continue
            if in_code:
                continue
            for match in LINK.finditer(line):
                target = match.group(1)
                if re.match(r"[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
                    continue  # http(s), mailto, … and anchors within the page
                relative = target.split("#", 1)[0]
                if not (page.parent / relative).exists():
                    broken.append(f"{where(page, line_no)}: link to {target} does not resolve")
    return broken


def test_every_referenced_repository_file_exists():
    broken = broken_paths(scanned_files())
    assert not broken, "referenced files missing:\n" + "\n".join(broken)


def test_every_cited_docs_section_exists():
    broken = broken_sections(scanned_files())
    assert not broken, "cited sections missing:\n" + "\n".join(broken)


def test_no_bare_design_citation_remains():
    bare = bare_design_citations(scanned_files())
    assert not bare, "bare design citations:\n" + "\n".join(bare)


def test_every_relative_link_in_the_readme_and_docs_resolves():
    broken = broken_links(markdown_pages())
    assert not broken, "broken links:\n" + "\n".join(broken)


def test_the_readme_is_short():
    lines = (REPO / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, (
        f"README.md:{len(lines)}: {len(lines)} lines, at most {README_MAX_LINES}"
    )


def test_the_checks_find_a_broken_reference(tmp_path):
    """The checks are able to fail: a page with one broken reference of each kind is reported.

    The scan of the repository skips this file, which holds them on purpose."""
    page = tmp_path / "probe.md"
    page.write_text(
        "See docs/no_such_page.md and benchmarks/results/no_such_file.csv.\n"
        "See docs/design.md §99 and docs/cave.md §NoSuchWord; docs/cave.md §6 exists.\n"
        "See DESIGN §6.\n"
        "A [link](no_such_file.md) and ![image](figures/no_such_figure.png); [web](https://example.org).\n"
        "Paper citations are not references: paper §4.1, eq. (3).\n",
        encoding="utf-8",
    )
    paths = broken_paths([page])
    sections = broken_sections([page])
    bare = bare_design_citations([page])
    links = broken_links([page])
    assert paths == [
        "probe.md:1: docs/no_such_page.md does not exist",
        "probe.md:1: benchmarks/results/no_such_file.csv does not exist",
    ]
    assert [r.split(": ")[-1] for r in sections] == [
        "no section 99 in docs/design.md",
        "no section NoSuchWord in docs/cave.md",
    ]
    assert all(r.startswith("probe.md:2:") for r in sections)
    assert len(bare) == 1 and bare[0].startswith("probe.md:3:")
    assert links == [
        "probe.md:4: link to no_such_file.md does not resolve",
        "probe.md:4: link to figures/no_such_figure.png does not resolve",
    ]
