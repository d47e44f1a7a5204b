"""The settings of the speed-against-accuracy studies: one knob at a time around a mine's config.

Each knob is a config key; a setting is the validated config with that one key changed (and, for the
shear cell's particle count, the cell's plan area scaled with it so the layer keeps its height). The
finest value of each knob's list is its reference; the config's own value is always one of the
settings (the default). Settings are plain configs, so the DEM rules key them by the same hashes as
the main workflow's runs.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

STUDIES = ("shear_cell", "cave", "comminution")


@dataclass(frozen=True)
class Knob:
    """A numerical knob: its config key, which way is finer, and its axis label (with unit)."""

    key: str
    finer: Literal["larger", "smaller"]
    label: str
    integer: bool = False


KNOBS: dict[str, dict[str, Knob]] = {
    "shear_cell": {
        "particles": Knob("shear_cell.particles", "larger", "particles (cell area scaled with them)", True),
        "timestep_fraction": Knob("numerics.timestep_fraction", "smaller", "timestep / critical time (-)"),
        "sample_every_steps": Knob("shear_cell.sample_every_steps", "smaller", "steps between samples", True),
        "strain_target": Knob("shear_cell.strain_target", "larger", "shear strain of the run Γ_max (-)"),
        "kn_n_per_m": Knob("shear_cell.kn_n_per_m", "larger", "normal stiffness K_n (N/m)"),
    },
    "cave": {
        "element_radius_m": Knob("cave.sector.element_radius_m", "smaller", "element radius R (m)"),
        "event_steps": Knob("cave.draw.event_steps", "larger", "steps per draw event (slower draw)", True),
        "sample_every_events": Knob(
            "cave.draw.sample_every_events", "smaller", "draw events between frames", True
        ),
        "strain_interval_months": Knob(
            "cave.zones.strain_interval_months", "smaller", "strain measuring interval (month of draw)"
        ),
        "column_height_m": Knob("cave.sector.column_height_m", "larger", "modelled column height (m)"),
    },
    "comminution": {
        "size_ratio": Knob("size_classes.ratio", "smaller", "sieve ratio (-)"),
        "energy_bins": Knob(
            "speed_accuracy.energy_bins", "larger", "energy bins (0 = one product per element)", True
        ),
    },
}
"""Every knob of every study. ``energy_bins`` is not a mine key: 0 (one product per element) is the
method the workflow uses and the exact reference."""


@dataclass(frozen=True)
class Setting:
    """One run of a study: ``knob`` set to ``value`` in ``config`` (all other values the mine's)."""

    study: str
    knob: str
    value: float
    is_default: bool
    is_reference: bool
    config: dict[str, Any]

    @property
    def label(self) -> str:
        """``knob~value``: the setting's name in paths and tables."""
        return f"{self.knob}~{self.value:g}"


def _get(cfg: Mapping[str, Any], dotted: str) -> Any:
    node: Any = cfg
    for part in dotted.split("."):
        node = node[part]
    return node


def _set(cfg: dict[str, Any], dotted: str, value: Any) -> None:
    *path, last = dotted.split(".")
    node = cfg
    for part in path:
        node = node[part]
    node[last] = value


def study_base(cfg: Mapping[str, Any], study: str) -> dict[str, Any]:
    """The config every setting of ``study`` starts from: the mine's, with the cave study's sector
    and report months for the cave, drawn at the mine's constant ``draw_rate_t_per_day`` (not by its
    schedule: the study's months are its own; the sector keys were validated with the rest)."""
    base = copy.deepcopy(dict(cfg))
    if study == "cave":
        cave_study = cfg["speed_accuracy"]["cave"]
        base["cave"]["sector"].update(cave_study["sector"])
        base["mine"]["report_months"] = list(cave_study["report_months"])
        base["cave"]["draw"]["schedule_csv"] = None
    return base


def default_value(base: Mapping[str, Any], study: str, knob: str) -> float:
    """The knob's value in the study's base config (0 energy bins: one product per element)."""
    if knob == "energy_bins":
        return 0.0
    return float(_get(base, KNOBS[study][knob].key))


def apply_setting(base: Mapping[str, Any], study: str, knob: str, value: float) -> dict[str, Any]:
    """``base`` with ``knob`` set to ``value`` (a new dict; ``base`` is not changed)."""
    spec = KNOBS[study][knob]
    cfg = copy.deepcopy(dict(base))
    if knob == "energy_bins":
        return cfg
    cast = int(value) if spec.integer else float(value)
    if knob == "particles":
        scale = math.sqrt(cast / float(cfg["shear_cell"]["particles"]))
        cfg["shear_cell"]["length_x_m"] *= scale
        cfg["shear_cell"]["length_y_m"] *= scale
    _set(cfg, spec.key, cast)
    return cfg


def _reference(values: list[float], finer: str, knob: str) -> float:
    if knob == "energy_bins":
        return 0.0  # one product per element is exact
    return max(values) if finer == "larger" else min(values)


def study_settings(cfg: Mapping[str, Any], study: str) -> list[Setting]:
    """Every setting of ``study`` (knob by knob, values ascending); the default appears once per knob."""
    if study not in KNOBS:
        raise ValueError(f"unknown study {study!r}; choose one of {STUDIES}")
    base = study_base(cfg, study)
    lists = cfg["speed_accuracy"][study]
    settings = []
    for knob, spec in KNOBS[study].items():
        default = default_value(base, study, knob)
        values = sorted({float(v) for v in lists[knob]} | {default})
        reference = _reference(values, spec.finer, knob)
        for value in values:
            settings.append(
                Setting(
                    study=study,
                    knob=knob,
                    value=value,
                    is_default=value == default,
                    is_reference=value == reference,
                    config=apply_setting(base, study, knob, value),
                )
            )
    return settings
