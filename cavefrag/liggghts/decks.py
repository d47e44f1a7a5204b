"""Render LIGGGHTS decks from the templates in ``liggghts_inputs/``.

A template is LIGGGHTS input text with named slots ``{{name}}`` and sections: a line
``#@section NAME`` starts a section, ``#@include NAME`` pastes another section in, and the lines
between ``#@for ROW in NAME`` and ``#@end`` are repeated once per row of the :class:`Records` value
``NAME``, with ``{{ROW.field}}`` taking that row's field (for a variable number of drawpoints, say;
loops may nest). Slots are filled only with checked values (docs/design.md §11; LIGGGHTS has a ``shell``
command):

* ``int`` and ``float`` (finite; ``bool`` is refused), written in full precision;
* :class:`Choice`, a name from a fixed tuple of allowed names;
* :class:`DeckPath`, a relative file path made of ``[A-Za-z0-9_./-]`` only (no ``..``), with at
  most one ``*`` in its file name (a dump's step wildcard);
* :class:`Identifiers`, a list of LIGGGHTS names (dump columns, compute keywords) written space
  separated, each a letter followed by ``[A-Za-z0-9_]`` and at most one index ``[N]``;
* :class:`Records`, the rows of a ``#@for`` loop, each a mapping of field → one of the above.

Anything else — above all a raw string from a config — is a ``ValueError`` before a deck exists.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from cavefrag.core.resources import TEMPLATE_DIR, repository_file

_SLOT = re.compile(r"\{\{([a-z_][a-z0-9_]*)\}\}")
_ROW_SLOT = re.compile(r"\{\{([a-z_][a-z0-9_]*)\.([a-z_][a-z0-9_]*)\}\}")
_FOR = re.compile(r"^#@for\s+([a-z_][a-z0-9_]*)\s+in\s+([a-z_][a-z0-9_]*)\s*$")
_END = re.compile(r"^#@end\s*$")
_SECTION = re.compile(r"^#@section\s+([a-z_]+)\s*$")
_INCLUDE = re.compile(r"^#@include\s+([a-z_]+)\s*$")
# fullmatch, not "$" (a final "\n" would pass); one "*" (a dump's step) in the file name only
_SAFE_PATH = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_./-]*(\*[A-Za-z0-9_.-]*)?")
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*(\[[0-9]+\])?")


@dataclass(frozen=True)
class Choice:
    """A name that must be one of ``allowed`` (e.g. the contact model)."""

    value: str
    allowed: tuple[str, ...]

    def __post_init__(self) -> None:
        if self.value not in self.allowed:
            raise ValueError(f"{self.value!r} is not one of the allowed names {list(self.allowed)}")


@dataclass(frozen=True)
class DeckPath:
    """A relative path written into a deck (restart or dump file)."""

    value: str

    def __post_init__(self) -> None:
        if not isinstance(self.value, str) or not _SAFE_PATH.fullmatch(self.value) or ".." in self.value:
            raise ValueError(
                f"deck path {self.value!r} must be relative and use only [A-Za-z0-9_./-] "
                "(and one '*' in the file name)"
            )


@dataclass(frozen=True)
class Identifiers:
    """Names written space separated into a deck, e.g. the columns of a dump (``c_pgl[13]``, ``vx``)."""

    names: tuple[str, ...]

    def __post_init__(self) -> None:
        names = tuple(self.names) if isinstance(self.names, tuple | list) else ()
        bad = [n for n in names if not isinstance(n, str) or not _IDENTIFIER.fullmatch(n)]
        if not names or bad:
            raise ValueError(
                f"identifiers {self.names!r} must be a non-empty list of plain names; bad: {bad}"
            )
        object.__setattr__(self, "names", names)

    @property
    def value(self) -> str:
        return " ".join(self.names)


ScalarSlot = int | float | Choice | DeckPath | Identifiers


@dataclass(frozen=True)
class Records:
    """Rows of a ``#@for`` loop: each row maps the same field names to slot values (checked here)."""

    rows: tuple[Mapping[str, ScalarSlot], ...]

    def __post_init__(self) -> None:
        rows = tuple(self.rows) if isinstance(self.rows, tuple | list) else None
        if rows is None or not all(isinstance(row, Mapping) for row in rows):
            raise ValueError(f"records must be a list of mappings, got {self.rows!r}")
        fields = set(rows[0]) if rows else set()
        for index, row in enumerate(rows):
            if set(row) != fields:
                raise ValueError(f"record {index} has fields {sorted(row)}, record 0 has {sorted(fields)}")
            for field, value in row.items():
                format_slot(f"[{index}].{field}", value)  # refuses anything but a checked value
        object.__setattr__(self, "rows", tuple(dict(row) for row in rows))


SlotValue = ScalarSlot | Records


def format_slot(name: str, value: object) -> str:
    """The text for one slot, or ``ValueError`` naming the slot and the refused value."""
    if isinstance(value, Records):
        raise ValueError(f"deck slot '{name}' is a list of records: use it in a #@for loop")
    if isinstance(value, Choice | DeckPath | Identifiers):
        return value.value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"deck slot '{name}' needs a number, got {type(value).__name__} {value!r}")
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"deck slot '{name}' must be finite, got {value!r}")
    return str(value) if isinstance(value, int) else repr(float(value))


def parse_sections(text: str) -> dict[str, list[str]]:
    """Split template text into its named sections (lines without the markers)."""
    sections: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in text.splitlines():
        match = _SECTION.match(line)
        if match:
            current = sections.setdefault(match.group(1), [])
        elif current is not None:
            current.append(line)
    return sections


def render(text: str, section: str, values: Mapping[str, SlotValue]) -> str:
    """Render ``section`` of template ``text`` with ``values``; every slot must be filled and used."""
    sections = parse_sections(text)
    if section not in sections:
        raise ValueError(f"template has no section {section!r}; sections: {sorted(sections)}")
    lines = _expand(sections, section, ())
    sources = [m.group(2) for line in lines if (m := _FOR.match(line))]
    wanted = set(_SLOT.findall("\n".join(lines))) | set(sources)
    missing = sorted(wanted - set(values))
    if missing:
        raise ValueError(f"deck section {section!r} needs values for {missing}")
    for name in sources:
        if not isinstance(values[name], Records):
            raise ValueError(f"deck loop over '{name}' needs Records, got {type(values[name]).__name__}")
    body = "\n".join(_unroll(lines, values, {})) + "\n"
    stray = _ROW_SLOT.search(body)
    if stray:
        raise ValueError(f"deck slot '{stray.group(1)}.{stray.group(2)}' is used outside its #@for loop")
    formatted = {name: format_slot(name, values[name]) for name in set(_SLOT.findall(body))}
    return _SLOT.sub(lambda m: formatted[m.group(1)], body)


def _unroll(lines: list[str], values: Mapping[str, SlotValue], rows: dict[str, Mapping]) -> list[str]:
    """``lines`` with every ``#@for`` block repeated per record and its ``{{row.field}}`` filled."""
    out: list[str] = []
    index = 0
    while index < len(lines):
        line = lines[index]
        match = _FOR.match(line)
        if _END.match(line):
            raise ValueError("#@end without a #@for")
        if not match:
            out.append(_ROW_SLOT.sub(lambda m: _row_value(m, rows), line))
            index += 1
            continue
        depth, stop = 1, index + 1
        while stop < len(lines) and depth:
            depth += 1 if _FOR.match(lines[stop]) else -1 if _END.match(lines[stop]) else 0
            stop += 1
        if depth:
            raise ValueError(f"'{line}' has no #@end")
        row_name, source = match.groups()
        for row in values[source].rows:  # type: ignore[union-attr]
            out.extend(_unroll(lines[index + 1 : stop - 1], values, {**rows, row_name: row}))
        index = stop
    return out


def _row_value(match: re.Match[str], rows: Mapping[str, Mapping]) -> str:
    row_name, field = match.groups()
    if row_name not in rows:
        return match.group(0)  # not a loop variable here: reported as stray by render
    if field not in rows[row_name]:
        raise ValueError(f"deck slot '{row_name}.{field}': the records have no field {field!r}")
    return format_slot(f"{row_name}.{field}", rows[row_name][field])


def render_template(name: str, section: str, values: Mapping[str, SlotValue]) -> str:
    """Render a section of ``liggghts_inputs/<name>``."""
    return render(repository_file(TEMPLATE_DIR / name).read_text(), section, values)


def write_deck(path: str | Path, deck: str) -> Path:
    """Write a rendered deck (its folder is created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(deck)
    return path


def _expand(sections: dict[str, list[str]], name: str, stack: tuple[str, ...]) -> list[str]:
    if name in stack:
        raise ValueError(f"template sections include each other: {' -> '.join((*stack, name))}")
    if name not in sections:
        raise ValueError(f"template includes unknown section {name!r}")
    out: list[str] = []
    for line in sections[name]:
        match = _INCLUDE.match(line)
        out.extend(_expand(sections, match.group(1), (*stack, name)) if match else [line])
    return out
