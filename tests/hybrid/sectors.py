"""Fake DEM outputs for the tests of the workflow jobs: a ``histories.h5`` element table and its
``draw_log.csv`` of a small two-drawpoint draw, the default mine's validated config, its primary PSD
on disk, and the hybrid stages and circuit run on them as the workflow's rules write them (no
LIGGGHTS)."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import yaml

from cavefrag.cave.histories import WORK_FIELDS
from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_flowsheet, run_flowsheet
from cavefrag.comminution.psd_table import read_psd_csv, write_psd_csv
from cavefrag.config import validate_config
from cavefrag.core.stages import CAVE_STAGES, CONTRAST_STAGE, SAG_FEED_STAGE
from cavefrag.hybrid.jobs import cave_hybrid, cave_nominal
from cavefrag.hybrid.rule_params import hybrid_config, hybrid_params
from cavefrag.hybrid.windows import reporting_windows

REPO = Path(__file__).resolve().parents[2]
WARM_UP_MONTHS = 1.0
"""DEM months of the fake draw before the mine's month 0."""


def default_config(**cave: object) -> dict:
    """The default mine (``config/config.yaml``) validated, with ``cave`` keys overridden; ξ's
    uncertainty follows: from the shear cell with ξ, lognormal for a nominal cave (no sieving to
    back-analyse)."""
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg["cave"].update(cave)
    xi_input = cfg["uncertainty"]["inputs"]
    if cave.get("shear_efficiency_xi") == "from_shear_cell":
        xi_input["cave.shear_efficiency_xi"] = {"distribution": "from_shear_cell"}
    if cave.get("loading") == "nominal":
        xi_input["cave.shear_efficiency_xi"] = {"distribution": "lognormal", "log_sd": 0.5}
        cfg["measured"].pop("synthetic")
    return validate_config(cfg)


def write_primary(cfg: dict, path: Path) -> Path:
    """The config's primary PSD as ``psd/primary.csv`` writes it."""
    grid = psd.grid_from_config(cfg["size_classes"])
    write_psd_csv(path, grid, psd.primary_from_config(cfg["primary_psd"], grid))
    return path


def write_fake_draw(folder: Path, elements: int = 120, drawn: int = 100, seed: int = 7) -> tuple[Path, Path]:
    """``histories.h5`` (the per-element table the hybrid stages read) and ``draw_log.csv`` of
    ``drawn`` of ``elements`` elements drawn at two drawpoints over DEM months 0–13 (the first
    :data:`WARM_UP_MONTHS` the warm-up), as ``cave_histories`` writes them."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    ids = np.arange(1, elements + 1) * 3
    histories, draw_log = folder / "histories.h5", folder / "draw_log.csv"
    with h5py.File(histories, "w") as h5:
        h5.attrs["config_hash"] = "fake"
        h5.attrs["warm_up_months"] = WARM_UP_MONTHS
        table = h5.create_group("elements")
        table["id"] = ids
        table["entry_month"] = rng.uniform(-3.0, 8.0, elements)
        table["gamma"] = np.where(rng.uniform(size=elements) < 0.05, 0.0, rng.lognormal(0.5, 0.8, elements))
        table["stress_gamma_pa"] = rng.lognormal(13.0, 1.0, elements)
        for name in WORK_FIELDS:
            table[name] = rng.lognormal(10.0, 1.5, elements)
        table["max_mean_stress_pa"] = rng.normal(2e6, 1.5e6, elements)
        table["max_interval_mean_stress_pa"] = rng.lognormal(14.0, 0.7, elements)
        for name in ("months_plug", "months_shearing", "months_stagnant"):
            table[name] = rng.uniform(0.0, 4.0, elements)
    chosen = rng.permutation(ids)[:drawn]
    month = np.sort(rng.uniform(0.0, 12.99, drawn))
    pd.DataFrame(
        {
            "id": chosen,
            "drawpoint": np.arange(drawn) % 2,
            "step": (month * 1000).astype(int),
            "mass_kg": rng.uniform(8e3, 1.4e4, drawn),
            "radius_m": rng.uniform(0.9, 1.1, drawn),
            "x_m": rng.uniform(0.0, 15.0, drawn),
            "y_m": rng.uniform(0.0, 18.0, drawn),
            "z_m": rng.uniform(0.0, 2.0, drawn),
            "month": month,
        }
    ).to_csv(draw_log, index=False)
    return histories, draw_log


@dataclass(frozen=True)
class Workflow:
    """The files the hybrid stages and the circuit write for one mine (as the rules name them)."""

    cfg: dict
    folder: Path
    windows: list[str]
    circuit: list[str]
    primary: Path
    histories: Path | None
    draw_log: Path | None
    outputs: dict[str, Path]

    def psd(self, stage: str, window: str) -> Path:
        """``psd/<stage>_<window>.csv`` (the cave stages, the circuit's devices and the SAG feed)."""
        return self.folder / "psd" / f"{stage}_{window}.csv"

    def stage_csvs(self, stages: list[str]) -> list[Path]:
        """The PSDs of ``stages``, window by window (the order the rules give them)."""
        return [self.psd(stage, w) for w in self.windows for stage in stages]


def run_workflow(cfg: dict, folder: Path) -> Workflow:
    """The hybrid stages of ``cfg`` (on a fake DEM draw, or the nominal path) and the circuit after
    each window's drawpoint, as the rules ``cave_hybrid``/``cave_nominal`` and ``circuit`` write them."""
    windows = [w.label for w in reporting_windows(cfg["mine"]["report_months"])]
    dem = cfg["cave"]["loading"] == "dem"
    primary = write_primary(cfg, folder / "psd" / "primary.csv")
    outputs = {f"{stage}_{w}": folder / "psd" / f"{stage}_{w}.csv" for stage in CAVE_STAGES for w in windows}
    outputs |= {f"xi1_{w}": folder / "psd" / f"{CONTRAST_STAGE}_{w}.csv" for w in windows}
    outputs |= {name: folder / "cave" / f"{name}.csv" for name in ("drawpoints", "batches", "elements")}
    outputs["energies"] = folder / "cave_energies.json"
    log = logging.getLogger("cavefrag.tests")
    histories = draw_log = None
    if dem:
        histories, draw_log = write_fake_draw(folder / "dem")
        config = hybrid_config(**hybrid_params(cfg, dem=True))
        cave_hybrid(config, primary, histories, draw_log, None, outputs, log)
    else:
        cave_nominal(hybrid_config(**hybrid_params(cfg, dem=False)), primary, windows, outputs, log)
    ore = {k: v for k, v in cfg["ore"].items() if k != "hardin"}  # the circuit rule's params
    devices = build_flowsheet(cfg["circuit"]["devices"], OreBreakage.from_config(ore))
    circuit = [device["name"] for device in cfg["circuit"]["devices"]]
    made = Workflow(cfg, folder, windows, circuit, primary, histories, draw_log, outputs)
    for w in windows:
        grid, drawpoint = read_psd_csv(made.psd("drawpoint", w))
        products = run_flowsheet(grid, drawpoint, devices)
        for name, product in products:
            write_psd_csv(made.psd(name, w), grid, product)
        write_psd_csv(made.psd(SAG_FEED_STAGE, w), grid, products[-1][1])
    return made
