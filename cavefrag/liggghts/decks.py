"""Render LIGGGHTS decks from the templates in ``liggghts_inputs/``.

A template is LIGGGHTS input text with named slots ``{{name}}`` and sections: a line
``#@section NAME`` starts a section, ``#@include NAME`` pastes another section in. Slots are
filled only with checked values (DESIGN §11; LIGGGHTS has a ``shell`` command):

* ``int`` and ``float`` (finite; ``bool`` is refused), written in full precision;
* :class:`Choice`, a name from a fixed tuple of allowed names;
* :class:`DeckPath`, a relative file path made of ``[A-Za-z0-9_./-]`` only (no ``..``);
* :class:`Identifiers`, a list of LIGGGHTS names (dump columns, compute keywords) written space
  separated, each a letter followed by ``[A-Za-z0-9_]`` and at most one index ``[N]``.

Anything else — above all a raw string from a config — is a ``ValueError`` before a deck exists.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from cavefrag.resources import TEMPLATE_DIR, repository_file

_SLOT = re.compile(r"\{\{([a-z_][a-z0-9_]*)\}\}")
_SECTION = re.compile(r"^#@section\s+([a-z_]+)\s*$")
_INCLUDE = re.compile(r"^#@include\s+([a-z_]+)\s*$")
_SAFE_PATH = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_./-]*")  # fullmatch: "$" would let a final "\n" in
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
            raise ValueError(f"deck path {self.value!r} must be relative and use only [A-Za-z0-9_./-]")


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


SlotValue = int | float | Choice | DeckPath | Identifiers


def format_slot(name: str, value: object) -> str:
    """The text for one slot, or ``ValueError`` naming the slot and the refused value."""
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
    body = "\n".join(lines) + "\n"
    wanted = set(_SLOT.findall(body))
    missing = sorted(wanted - set(values))
    if missing:
        raise ValueError(f"deck section {section!r} needs values for {missing}")
    formatted = {name: format_slot(name, values[name]) for name in wanted}
    return _SLOT.sub(lambda m: formatted[m.group(1)], body)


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
