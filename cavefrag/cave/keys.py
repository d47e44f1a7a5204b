"""The keys of the cave DEM runs: what the settle, the draw and the histories of one config read, and
the hashes of exactly those values (with the deck's text for the settle) that name their result
folders, so each run re-runs only when what it reads changes.
"""

from __future__ import annotations

import ast
import dataclasses
import hashlib
import io
import tokenize
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cavefrag.cave.kinematics import SHEAR_STRAIN_MEASURE
from cavefrag.cave.schedule_csv import read_schedule_csv
from cavefrag.core.hashing import config_hash
from cavefrag.core.resources import TEMPLATE_DIR, repository_file

HISTORY_FIELDS = (
    "id entry_month last_month n_samples n_intervals n_invalid_intervals first_position_m last_position_m "
    "displacement_m path_length_m mass_kg radius_m gamma stress_gamma_pa max_mean_stress_pa "
    "max_octahedral_shear_stress_pa max_interval_mean_stress_pa slip_work_j damping_work_j rolling_work_j "
    "months_plug months_shearing months_stagnant"
)
"""The per-element fields of ``histories.h5`` (:data:`cavefrag.cave.history_file.ELEMENT_FIELDS`, checked
by a test): part of the histories key, so a file without a field the hybrid reads is never reused."""
SETTLE_CONFIG_KEYS: dict[str, tuple[str, ...]] = {
    "mine": ("rock_density_kg_m3", "bulk_porosity"),
    "cave": ("sector", "dem"),
    "numerics": ("rayleigh_fraction",),
}
"""Every config value the settle reads; the settled sector is keyed by the hash of exactly these."""
DRAW_CONFIG_KEYS: dict[str, tuple[str, ...]] = {
    "mine": ("draw_rate_t_per_day", "report_months"),
    "cave": ("draw",),
}
"""What the draw reads in addition; a schedule change re-runs the draw, not the fill."""


def _select(cfg: Mapping[str, Any], keys: Mapping[str, tuple[str, ...]]) -> dict[str, dict[str, Any]]:
    """The ``keys`` of ``cfg`` with every mapping below them in sorted key order: the same values give the
    same params whatever order the config files wrote them in (Snakemake compares params with their order,
    so a shared DEM run would otherwise re-run for a mine that orders a section differently)."""
    return {section: {k: _sorted(cfg[section][k]) for k in names} for section, names in keys.items()}


def _sorted(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _sorted(value[k]) for k in sorted(value)}
    if isinstance(value, list):
        return [_sorted(v) for v in value]
    return value


def settle_params(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The settle's values of a validated config: ``{section: {key: value}}``. They include the MPI
    ranks (``cave.dem.ranks``): the fill is the same at any rank count (:mod:`cavefrag.cave.packing`),
    but the floating-point sums of the forces, and so the trajectories, change with the decomposition."""
    return _select(cfg, SETTLE_CONFIG_KEYS)


DECK_SOURCES = (
    TEMPLATE_DIR / "cave_sector.in",
    Path(__file__).with_name("packing.py"),
    Path(__file__).with_name("deck.py"),
    Path(__file__).with_name("schedule.py"),  # the plans whose segments the deck's clocks are
    Path(__file__).with_name("geometry.py"),
    Path(__file__).with_name("energy_dumps.py"),
)
"""The deck template and the modules that write its slot values, the element files and the meshes it
reads: their text is part of every cave DEM key, so a change of the deck re-runs the DEM."""


def deck_fingerprint() -> str:
    """SHA-256 of :data:`DECK_SOURCES` (in order); a Python module counts by its code only
    (:func:`code_tokens`), so moving an import or rewording a docstring does not re-run the DEM."""
    digest = hashlib.sha256()
    for path in DECK_SOURCES:
        text = repository_file(path).read_text()
        digest.update((code_tokens(text) if path.suffix == ".py" else text).encode())
    return digest.hexdigest()


def code_tokens(source: str) -> str:
    """Python ``source`` as its code tokens, one line per logical line: module-level imports,
    docstrings, comments, blank lines and line continuation left out."""
    tree = ast.parse(source)
    skipped: set[int] = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(node, ast.Module):
            skipped.update(_lines(n) for n in node.body if isinstance(n, ast.Import | ast.ImportFrom))
        if isinstance(body, list) and body and _is_docstring(body[0]):
            skipped.add(_lines(body[0]))
    drop = {line for span in skipped for line in span}
    kept, line_words = [], []
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type in (tokenize.INDENT, tokenize.DEDENT):  # structure, kept even on a docstring's line
            line_words.append("<indent>" if token.type == tokenize.INDENT else "<dedent>")
        elif token.start[0] in drop or token.type in (tokenize.COMMENT, tokenize.NL, tokenize.ENDMARKER):
            continue
        elif token.type == tokenize.NEWLINE:
            kept.append(" ".join(line_words))
            line_words = []
        else:
            line_words.append(token.string)
    kept.append(" ".join(line_words))
    return "\n".join(line for line in kept if line) + "\n"


def _lines(node: ast.stmt) -> range:
    return range(node.lineno, (node.end_lineno or node.lineno) + 1)


def _is_docstring(node: ast.stmt) -> bool:
    value = node.value if isinstance(node, ast.Expr) else None
    return isinstance(value, ast.Constant) and isinstance(value.value, str)


def draw_params(cfg: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The draw's own values of a validated config (besides :func:`settle_params`), with the rows of
    ``cave.draw.schedule_csv`` when one is named (its content keys the draw, not only its name)."""
    params = _select(cfg, DRAW_CONFIG_KEYS)
    path = cfg["cave"]["draw"].get("schedule_csv")
    if path:
        params["schedule"] = {"rows": [list(dataclasses.astuple(r)) for r in read_schedule_csv(path)]}
    return params


@dataclass(frozen=True)
class CaveDemKeys:
    """What the settle, the draw and the histories of one config read, and the hashes that key their
    results (each run re-runs only when what it reads changes)."""

    settle: dict[str, Any]
    draw: dict[str, Any]
    zones: dict[str, Any]

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> CaveDemKeys:
        return cls(settle_params(cfg), draw_params(cfg), dict(cfg["cave"]["zones"]))

    @property
    def settle_hash(self) -> str:
        return config_hash({"values": self.settle, "deck": deck_fingerprint()})

    @property
    def draw_hash(self) -> str:
        return config_hash({"settle": self.settle, "draw": self.draw})

    @property
    def histories_hash(self) -> str:
        return config_hash(
            {
                "draw": self.draw_hash,
                "zones": self.zones,
                "strain": SHEAR_STRAIN_MEASURE,
                "fields": HISTORY_FIELDS,
            }
        )


__all__ = [
    "DECK_SOURCES",
    "DRAW_CONFIG_KEYS",
    "HISTORY_FIELDS",
    "SETTLE_CONFIG_KEYS",
    "CaveDemKeys",
    "code_tokens",
    "deck_fingerprint",
    "draw_params",
    "settle_params",
]
