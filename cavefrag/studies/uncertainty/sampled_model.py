"""The mine's model with sampled inputs: the hybrid cave stages and the circuit, DEM histories fixed.

One DEM draw serves every sample, as one shear run serves every ξ: each drawn element keeps its own
loading (fall height, ∫σdΓ, maximum σ_oct) and mass, and a sample changes only what the hybrid
post-processing and the circuit make of it (paper §4: eq. 5 impact g·H, eq. 6 shear ξσΓ/ρ_bulk,
Hardin 1985 compression, the circuit's devices). Everything is vectorised over samples: a chunk of
samples is one array axis through the same model functions the deterministic workflow calls. The
elements' (window, bin) pairs are :mod:`cavefrag.studies.uncertainty.element_pairs`.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.circuit import build_flowsheet, run_flowsheet
from cavefrag.comminution.compression import (
    HardinParameters,
    fractal_limit,
    predicted_relative_breakage,
    shift_weight,
    void_ratio_from_porosity,
)
from cavefrag.comminution.energy import bulk_density, impact_specific_energy, specific_from_density
from cavefrag.core.stages import CAVE_STAGES, PRIMARY_STAGE, SAG_FEED_STAGE
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.studies.uncertainty.element_pairs import DrawnElements, PairLoading, pair_loading
from cavefrag.studies.uncertainty.input_keys import A_TIMES_B_KEY, XI_KEY

MASS_TOLERANCE = 1e-12
"""Largest |Σ retained − 1| of any sampled PSD (mass conservation per sample, window and stage)."""
CHUNK_VALUES = 3_000_000
"""Largest (samples × pairs × classes) or (samples × elements) array of one chunk of samples."""
PRIMARY_KEYS = ("primary_psd.x50_m", "primary_psd.n", "primary_psd.b")


@dataclass(frozen=True)
class SampledModel:
    """The mine's nominal model and which of its values the samples replace."""

    grid: psd.SizeGrid
    config: Mapping[str, Any]
    xi: float
    elements: DrawnElements
    pairs: PairLoading
    stage_names: tuple[str, ...]

    @classmethod
    def build(
        cls,
        grid: psd.SizeGrid,
        config: Mapping[str, Any],
        xi: float,
        elements: DrawnElements,
        element_bins: int | None,
    ) -> SampledModel:
        material = CaveMaterial.from_config(config, xi=xi)
        pairs = pair_loading(elements, material, element_bins)
        circuit = [device["name"] for device in config["circuit"]["devices"]]
        return cls(grid, config, xi, elements, pairs, (PRIMARY_STAGE, *CAVE_STAGES, *circuit, SAG_FEED_STAGE))

    def run(self, values: Mapping[str, NDArray[np.float64]]) -> NDArray[np.float64]:
        """PSDs (samples, windows, stages, n) for sampled ``values`` {input key: (samples,)}; the
        stages are :attr:`stage_names` (primary, cave stages, every circuit device, SAG feed)."""
        cave = self.cave_stages(values)
        count, n_windows = cave.shape[:2]
        out = np.empty((count, n_windows, len(self.stage_names), self.grid.n))
        out[:, :, : cave.shape[2]] = cave
        ore_values = _ore_values(self.config, values)
        ore = OreBreakage.from_config(self.config["ore"])
        ore_rows = ore.with_values(**ore_values) if ore_values else ore
        devices = build_flowsheet(_device_specs(self.config["circuit"]["devices"], values), ore_rows)
        for k in range(n_windows):
            products = run_flowsheet(self.grid, cave[:, k, -1], devices)
            for j, (_, product) in enumerate(products, start=cave.shape[2]):
                out[:, k, j] = product
            out[:, k, -1] = products[-1][1]
        _check_mass(out)
        return out

    def cave_stages(self, values: Mapping[str, NDArray[np.float64]]) -> NDArray[np.float64]:
        """The first 1 + len(CAVE_STAGES) stages of :meth:`run` (primary to drawpoint), (samples,
        windows, 4, n): all the back-analysis needs."""
        count = len(next(iter(values.values())))
        cfg = self.config
        ore_values = _ore_values(cfg, values)
        ore = OreBreakage.from_config(cfg["ore"])
        ore_pairs = ore.with_values(**{k: v[:, None] for k, v in ore_values.items()}) if ore_values else ore
        primary = _primary(self.grid, cfg["primary_psd"], values, count)
        porosity = values.get("mine.bulk_porosity")
        rho = bulk_density(
            cfg["mine"]["rock_density_kg_m3"], cfg["mine"]["bulk_porosity"] if porosity is None else porosity
        )
        xi = values.get(XI_KEY, np.full(count, self.xi))
        pairs = self.pairs
        if "cave.air_gap_m" in values:
            heights = np.broadcast_to(values["cave.air_gap_m"][:, None], (count, pairs.count))
        else:
            heights = np.broadcast_to(pairs.fall_height_m, (count, pairs.count))
        one_height = bool(np.all(heights == heights[:, :1]))
        impact_energy = impact_specific_energy(heights[:, :1] if one_height else heights)
        feed = np.broadcast_to(primary[:, None, :], (*impact_energy.shape, self.grid.n))
        impact = impact_breakage(self.grid, feed, impact_energy, ore_pairs)
        shear_energy = specific_from_density(
            xi[:, None] * pairs.shear_work_pa, np.asarray(rho).reshape(-1, 1)
        )
        shear = impact_breakage(
            self.grid, np.broadcast_to(impact, (count, pairs.count, self.grid.n)), shear_energy, ore_pairs
        )
        relative = self._relative_breakage(values, porosity, count)
        ultimate, b_p0, span = fractal_limit(self.grid, shear, cfg["ore"]["hardin"]["fractal_dimension"])
        member = pairs.pairs.member
        w = pairs.pairs.mean(shift_weight(relative, b_p0[:, member], span[:, member]))
        compressed = (1.0 - w[..., None]) * shear + w[..., None] * ultimate
        n_windows = len(self.elements.window_labels)
        blend = np.zeros((pairs.count, n_windows))
        blend[np.arange(pairs.count), pairs.pairs.group] = pairs.weight
        out = np.empty((count, n_windows, 1 + len(CAVE_STAGES), self.grid.n))
        out[:, :, 0] = primary[:, None]
        out[:, :, 1] = impact[:, :1] if one_height else np.einsum("spn,pw->swn", impact, blend)
        out[:, :, 2] = np.einsum("spn,pw->swn", shear, blend)
        out[:, :, 3] = np.einsum("spn,pw->swn", compressed, blend)
        _check_mass(out)
        return out

    def _relative_breakage(
        self, values: Mapping[str, NDArray[np.float64]], porosity: NDArray[np.float64] | None, count: int
    ) -> NDArray[np.float64]:
        """Hardin's (1985) B_r of every element, (samples, elements) or (1, elements) when no sampled
        value changes it."""
        hardin_cfg = self.config["ore"]["hardin"]
        params = {
            name: values[f"ore.hardin.{name}"][:, None]
            for name in ("strength_pa", "n_b")
            if f"ore.hardin.{name}" in values
        }
        hardin = HardinParameters.from_config({**hardin_cfg, **params})
        loading = self.elements.loading
        void = loading.void_ratio if porosity is None else void_ratio_from_porosity(porosity)[:, None]
        relative = predicted_relative_breakage(loading.octahedral_stress_pa, void, hardin)
        return np.broadcast_to(
            relative, (count if relative.ndim == 2 else 1, loading.octahedral_stress_pa.size)
        )


def _check_mass(psds: NDArray[np.float64]) -> None:
    error = np.abs(psds.sum(axis=-1) - 1.0).max(initial=0.0)
    if not error <= MASS_TOLERANCE:
        raise ValueError(f"a sampled PSD loses mass (|Σ − 1| = {error:.3g})")


def _ore_values(
    cfg: Mapping[str, Any], values: Mapping[str, NDArray[np.float64]]
) -> dict[str, NDArray[np.float64]]:
    """The sampled ore values as keywords of :meth:`OreBreakage.with_values` (A = A·b / b)."""
    out = {}
    b = values.get("ore.b_t_per_kwh")
    if b is not None:
        out["b_t_per_kwh"] = b
    if A_TIMES_B_KEY in values:
        out["a_pct"] = values[A_TIMES_B_KEY] / (cfg["ore"]["b_t_per_kwh"] if b is None else b)
    elif "ore.a_pct" in values:
        out["a_pct"] = values["ore.a_pct"]
    if "ore.t_family.scale" in values:
        out["t_family_scale"] = values["ore.t_family.scale"]
    return out


def _primary(
    grid: psd.SizeGrid, primary_cfg: Mapping[str, Any], values: Mapping[str, NDArray[np.float64]], count: int
) -> NDArray[np.float64]:
    """The primary PSD of every sample (samples, n): the config's, or rebuilt from sampled x50/n/b."""
    sampled = {key.split(".")[1]: values[key] for key in PRIMARY_KEYS if key in values}
    if not sampled:
        return np.broadcast_to(psd.primary_from_config(primary_cfg, grid), (count, grid.n))
    rows = [
        psd.primary_from_config({**primary_cfg, **{k: float(v[i]) for k, v in sampled.items()}}, grid)
        for i in range(count)
    ]
    return np.array(rows)


def _device_specs(
    devices: Sequence[Mapping[str, Any]], values: Mapping[str, NDArray[np.float64]]
) -> list[dict[str, Any]]:
    """The circuit's device list with sampled values (arrays over samples) in place."""
    specs = copy.deepcopy(list(devices))

    def fill(items: list[dict[str, Any]]) -> None:
        for spec in items:
            for key in list(spec):
                sampled = values.get(f"circuit.{spec['name']}.{key}")
                if sampled is not None:
                    spec[key] = sampled
            fill(spec.get("oversize", []))

    fill(specs)
    return specs


__all__ = [
    "CHUNK_VALUES",
    "MASS_TOLERANCE",
    "SampledModel",
]
