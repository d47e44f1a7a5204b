"""How far to trust a forecast: P5/P50/P95 bands of every sampled PSD and statistic, and Sobol
sensitivity indices (SALib; Saltelli 2002, Saltelli et al. 2010, Jansen 1999) of the key forecasts.

The inputs, their samples and the model runs are :mod:`cavefrag.studies.uncertainty.inputs`,
:mod:`cavefrag.studies.uncertainty.sampling` and :mod:`cavefrag.studies.uncertainty.propagation`;
this module turns their arrays into the tables the workflow writes (SI units, and % where a column
says so).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.comminution import psd
from cavefrag.comminution.psd import SizeGrid
from cavefrag.core.schema import load_schema
from cavefrag.core.stages import SAG_FEED_STAGE
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import nominal_loading
from cavefrag.hybrid.windows import element_loading, shear_efficiency
from cavefrag.studies.uncertainty.element_pairs import DrawnElements
from cavefrag.studies.uncertainty.inputs import UncertainInput, derived_xi, resolve_inputs
from cavefrag.studies.uncertainty.propagation import STATISTICS, Propagated
from cavefrag.studies.uncertainty.sampled_model import SampledModel
from cavefrag.studies.uncertainty.sampling import (
    InputSamples,
    check_samples,
    correlation_matrix,
    posterior_correlations,
    sample_inputs,
)

BAND_PERCENTILES = (5.0, 50.0, 95.0)
"""Percentiles of the bands (the P5–P95 band is the 90 % band)."""
STATISTIC_UNITS = {"p50_m": "m", "p80_m": "m", "percent_below_1mm": "%", "percent_oversize": "%"}
SENSITIVITY_OUTPUTS = (
    ("drawpoint", "p80_m"),
    ("drawpoint", "percent_below_1mm"),
    (SAG_FEED_STAGE, "p80_m"),
)
"""The forecasts whose Sobol indices are computed, each in the last reporting window."""


@dataclass(frozen=True)
class UncertaintyStudy:
    """A mine's uncertain inputs and its sampled model, ready to sample and propagate."""

    config: Mapping[str, Any]
    inputs: list[UncertainInput]
    model: SampledModel
    xi_record: dict[str, Any]
    extra_correlations: list[dict[str, Any]]

    @classmethod
    def prepare(
        cls,
        config: Mapping[str, Any],
        window_labels: Sequence[str],
        *,
        histories: str | Path | None = None,
        draw_log: str | Path | None = None,
        xi_b: Mapping[str, Any] | None = None,
        backanalysis: Mapping[str, Any] | None = None,
        element_bins: int | str | None = "config",
    ) -> UncertaintyStudy:
        """From a validated config (sections mine, ore, cave, primary_psd, size_classes, circuit,
        uncertainty): the DEM's drawn elements (``histories``, ``draw_log``) or the nominal path,
        ξ and the derived ξ distributions from ``xi_b`` (xi_b.json) and ``backanalysis``
        (xi_backanalysis.json). ``element_bins``: the config's, or this number (None: exact)."""
        grid = psd.grid_from_config(config["size_classes"])
        xi, record = shear_efficiency(config["cave"], xi_b)
        derived = derived_xi(xi_b, backanalysis)
        inputs = resolve_inputs(config, load_schema(), xi_nominal=xi, xi_derived=derived)
        if config["cave"]["loading"] == "dem":
            if histories is None or draw_log is None:
                raise ValueError("cave.loading = dem: the uncertainty study needs the DEM element histories")
            primary = psd.primary_from_config(config["primary_psd"], grid)
            sector = DrawnSector.from_files(
                histories, draw_log, grid, primary, config["mine"], config["cave"]
            )
            elements = DrawnElements(
                element_loading(sector.drawn, sector.void_ratio),
                sector.drawn["mass_kg"].to_numpy(float),
                sector.drawn["window"].to_numpy(),
                tuple(w.label for w in sector.windows),
                sector.drawn["drawpoint"].to_numpy(np.int64),
            )
        else:
            elements = DrawnElements.nominal(nominal_loading(config["cave"]), window_labels)
        bins = config["uncertainty"]["element_bins"] if element_bins == "config" else element_bins
        model = SampledModel.build(grid, config, xi, elements, bins)
        return cls(config, inputs, model, record, posterior_correlations(config, derived))

    def sample(self, base_samples: int | None = None) -> InputSamples:
        """Saltelli rows of the inputs (the config's base sample count unless given)."""
        section = self.config["uncertainty"]
        count = section["samples"] if base_samples is None else base_samples
        samples = sample_inputs(
            self.inputs,
            correlation_matrix(self.config, self.inputs, self.extra_correlations),
            count,
            section["seed"],
        )
        check_samples(self.config, samples)
        return samples


MODEL_SECTIONS = ("mine", "ore", "primary_psd", "size_classes", "circuit", "uncertainty")


def model_config(params: Any) -> dict[str, Any]:
    """The config sections of the sampled model from a rule's params
    (:func:`cavefrag.studies.rule_params.model_params`: these sections, ``cave`` and ``cave_extra``)."""
    cfg = {name: getattr(params, name) for name in MODEL_SECTIONS}
    cfg["cave"] = {**params.cave, **params.cave_extra}
    return cfg


def band_table(grid: SizeGrid, result: Propagated) -> pd.DataFrame:
    """P5/P50/P95 of the cumulative passing at every sieve, per window and stage (fractions)."""
    low, mid, high = np.percentile(result.band_passing, BAND_PERCENTILES, axis=0)
    rows = []
    for w, window in enumerate(result.window_labels):
        for s, stage in enumerate(result.stage_names):
            rows.append(
                pd.DataFrame(
                    {
                        "window": window,
                        "stage": stage,
                        "size_m": grid.upper_m,
                        "passing_p5": low[w, s],
                        "passing_p50": mid[w, s],
                        "passing_p95": high[w, s],
                        "passing_at_config": result.deterministic_passing[w, s],
                    }
                )
            )
    return pd.concat(rows, ignore_index=True)


def read_bands(
    path: str | Path, sizes_m: NDArray[np.float64]
) -> dict[tuple[str, str], tuple[NDArray, NDArray]]:
    """The P5 and P95 passing of every (window, stage) of a :func:`band_table` CSV, checked to be on
    the sieves ``sizes_m``."""
    table = pd.read_csv(path)
    out = {}
    for (window, stage), rows in table.groupby(["window", "stage"], sort=False):
        if not np.allclose(rows["size_m"].to_numpy(float), sizes_m, rtol=1e-12, atol=0.0):
            raise ValueError(f"{path}: the bands of {stage} {window} are not on this size grid")
        out[window, stage] = (rows["passing_p5"].to_numpy(float), rows["passing_p95"].to_numpy(float))
    return out


def band_label(base_samples: int) -> str:
    """Legend text of the shaded bands."""
    return f"P5–P95 band ({2 * base_samples} samples)"


def statistics_table(result: Propagated, band_rows: NDArray[np.int64]) -> pd.DataFrame:
    """P5/P50/P95 of P50, P80, % < 1 mm and % oversize per window and stage, over the band rows."""
    values = result.statistics[band_rows]
    low, mid, high = np.percentile(values, BAND_PERCENTILES, axis=0)
    rows = []
    for w, window in enumerate(result.window_labels):
        for s, stage in enumerate(result.stage_names):
            for k, name in enumerate(STATISTICS):
                rows.append(
                    {
                        "window": window,
                        "stage": stage,
                        "statistic": name,
                        "unit": STATISTIC_UNITS[name],
                        "p5": low[w, s, k],
                        "p50": mid[w, s, k],
                        "p95": high[w, s, k],
                        "at_config": result.deterministic_statistics[w, s, k],
                    }
                )
    return pd.DataFrame(rows)


def output_values(result: Propagated, stage: str, statistic: str) -> NDArray[np.float64]:
    """One statistic of one stage in the last window, for every sample row."""
    return result.statistics[:, -1, result.stage_names.index(stage), STATISTICS.index(statistic)]


def sobol_indices(
    samples: InputSamples, y: NDArray[np.float64], confidence_level: float, seed: int, resamples: int = 500
) -> dict[str, NDArray[np.float64]]:
    """First-order S1 and total ST Sobol indices with bootstrap confidence half-widths (SALib's Saltelli
    and Jansen estimators on the rows of :func:`sample_inputs`). An output that does not vary gives
    zeros (nothing to apportion)."""
    from SALib.analyze import sobol

    d = len(samples.keys)
    if not np.all(np.isfinite(y)):
        raise ValueError("a sampled output is not finite")
    if np.ptp(y) == 0.0:
        zeros = np.zeros(d)
        return {"S1": zeros, "S1_conf": zeros, "ST": zeros, "ST_conf": zeros}
    result = sobol.analyze(
        samples.problem,
        y,
        calc_second_order=False,
        num_resamples=resamples,
        conf_level=confidence_level,
        print_to_console=False,
        seed=seed,
    )
    return {name: np.asarray(result[name], float) for name in ("S1", "S1_conf", "ST", "ST_conf")}


def sensitivity_table(
    samples: InputSamples,
    result: Propagated,
    inputs: Sequence[UncertainInput],
    confidence_level: float,
    seed: int,
) -> pd.DataFrame:
    """Sobol indices of every :data:`SENSITIVITY_OUTPUTS` forecast on every input."""
    rows = []
    window = result.window_labels[-1]
    for stage, statistic in SENSITIVITY_OUTPUTS:
        y = output_values(result, stage, statistic)
        indices = sobol_indices(samples, y, confidence_level, seed)
        for k, item in enumerate(inputs):
            rows.append(
                {
                    "window": window,
                    "stage": stage,
                    "statistic": statistic,
                    "input": item.key,
                    "label": item.label,
                    "S1": indices["S1"][k],
                    "S1_conf": indices["S1_conf"][k],
                    "ST": indices["ST"][k],
                    "ST_conf": indices["ST_conf"][k],
                    "output_variance": float(np.var(y)),
                }
            )
    return pd.DataFrame(rows)


def summary_record(
    result: Propagated,
    samples: InputSamples,
    inputs: Sequence[UncertainInput],
    statistics: pd.DataFrame,
    sensitivity: pd.DataFrame,
    deterministic_passing: NDArray[np.float64],
    deterministic_stages: Sequence[str],
    seconds: float,
    section: Mapping[str, Any],
) -> dict[str, Any]:
    """What the run did and found: the samples, the inputs, the sampled model at the config values
    against the deterministic workflow's PSDs (``deterministic_passing`` (windows, stages, n) of
    ``deterministic_stages``: the binning error), the last window's bands (of ``statistics``, the
    :func:`statistics_table`) and the dominant inputs (of ``sensitivity``)."""
    at_config = np.stack(
        [result.deterministic_passing[:, result.stage_names.index(s)] for s in deterministic_stages], 1
    )
    gap_pp = 100.0 * np.abs(at_config - deterministic_passing).max(axis=(0, 2))
    last = statistics[statistics["window"] == result.window_labels[-1]]

    def band(stage: str, statistic: str) -> dict[str, float]:
        row = last[(last["stage"] == stage) & (last["statistic"] == statistic)].iloc[0]
        return {name: float(row[name]) for name in ("p5", "p50", "p95", "at_config")}

    bands = {f"{stage} {statistic}": band(stage, statistic) for stage, statistic in SENSITIVITY_OUTPUTS}
    dominant = {
        f"{stage} {statistic}": [
            {"input": r.input, "ST": r.ST, "ST_conf": r.ST_conf, "S1": r.S1, "S1_conf": r.S1_conf}
            for r in dominant_inputs(sensitivity, stage, statistic).itertuples()
        ]
        for stage, statistic in SENSITIVITY_OUTPUTS
    }
    p80 = bands["drawpoint p80_m"]
    return {
        "base_samples": samples.base_samples,
        "model_runs": int(samples.values.shape[0]),
        "band_samples": int(samples.band_rows.size),
        "element_bins": section["element_bins"],
        "seconds": seconds,
        "inputs": [
            {
                "key": i.key,
                "label": i.label,
                "distribution": i.distribution.describe(),
                "config_value": i.nominal,
            }
            for i in inputs
        ],
        "sampled_model_at_config_vs_workflow_max_passing_pp": dict(
            zip(deterministic_stages, map(float, gap_pp), strict=True)
        ),
        "last_window": result.window_labels[-1],
        "bands_last_window": bands,
        "dominant_inputs_last_window": dominant,
        "headline": (
            f"{result.window_labels[-1]} drawpoint P80 {p80['p50']:.3f} m, P5–P95 "
            f"{p80['p5']:.3f}–{p80['p95']:.3f} m (width {p80['p95'] - p80['p5']:.3f} m)"
        ),
    }


def dominant_inputs(table: pd.DataFrame, stage: str, statistic: str, count: int = 3) -> pd.DataFrame:
    """The ``count`` inputs with the largest total index for one forecast."""
    rows = table[(table["stage"] == stage) & (table["statistic"] == statistic)]
    return rows.sort_values("ST", ascending=False).head(count)


__all__ = [
    "BAND_PERCENTILES",
    "SENSITIVITY_OUTPUTS",
    "UncertaintyStudy",
    "band_label",
    "band_table",
    "dominant_inputs",
    "model_config",
    "output_values",
    "read_bands",
    "sensitivity_table",
    "sobol_indices",
    "statistics_table",
    "summary_record",
]
