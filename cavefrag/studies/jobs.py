"""The studies' workflow jobs: the uncertainty study, the joint ξ back-analysis and the shear-cell and
comminution speed-against-accuracy studies (``workflow/scripts/uncertainty.py``,
``xi_backanalysis.py``, ``speed_accuracy_shear.py``, ``speed_accuracy_comminution.py``; design.md
§10). Each reads its rule's inputs, writes its tables and JSON and its log lines; the charts of
:mod:`cavefrag.charts` (a higher layer) are the script's second call.

Plain arguments: paths, config sections (:func:`cavefrag.studies.uncertainty.study.model_config`,
:func:`cavefrag.hybrid.rule_params.hybrid_config`), a logger; a rule's named outputs are any mapping
of name → path (Snakemake's ``snakemake.output`` is one).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import file_record, read_json, write_dataframe_csv, write_json
from cavefrag.core.progress import Progress
from cavefrag.hybrid.backanalysis import fit_xi
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.hybrid.windows import element_loading, shear_efficiency
from cavefrag.shear_cell.study import StudyRun
from cavefrag.studies.comminution_study import comminution_study
from cavefrag.studies.joint_backanalysis import fit_joint
from cavefrag.studies.joint_predictions import Campaign, PredictionGrid, least_squares_predictor
from cavefrag.studies.settings import KNOBS, Setting
from cavefrag.studies.shear_study import shear_metrics, shear_table
from cavefrag.studies.speed_accuracy import annotate, benchmark_seconds, speed_accuracy_chart
from cavefrag.studies.uncertainty.drawpoint_bands import drawpoint_bands
from cavefrag.studies.uncertainty.propagation import propagate
from cavefrag.studies.uncertainty.study import (
    SENSITIVITY_OUTPUTS,
    UncertaintyStudy,
    band_table,
    dominant_inputs,
    sensitivity_table,
    statistics_table,
    summary_record,
)

Outputs = Mapping[str, str | Path]
"""A rule's named outputs: name → path."""


@dataclass(frozen=True)
class UncertaintyRun:
    """What the uncertainty job wrote that its chart draws: the Sobol table and the chart's title."""

    summary: dict[str, Any]
    sensitivity: pd.DataFrame
    chart_title: str


def uncertainty(
    cfg: Mapping[str, Any],
    windows: Sequence[str],
    deterministic_csvs: Sequence[str | Path],
    deterministic_stages: Sequence[str],
    description: str,
    outputs: Outputs,
    log: logging.Logger,
    *,
    histories: str | Path | None = None,
    draw_log: str | Path | None = None,
    xi_b_json: str | Path | None = None,
    backanalysis_json: str | Path | None = None,
) -> UncertaintyRun:
    """Rule ``uncertainty``: the sampled inputs through the hybrid stages and the circuit with the DEM
    element histories fixed (or the nominal path), P5/P50/P95 bands and Sobol indices.

    ``deterministic_csvs`` are the workflow's PSDs of ``deterministic_stages`` for every window (window
    by window) that the sampled model at the config values is compared with. Writes outputs
    ``bands``, ``statistics``, ``sensitivity`` and ``summary``; the chart (output ``chart``,
    :func:`cavefrag.charts.sensitivity.sensitivity_chart`) is drawn from the returned run."""
    started = time.perf_counter()
    study = UncertaintyStudy.prepare(
        cfg,
        windows,
        histories=histories,
        draw_log=draw_log,
        xi_b=read_json(xi_b_json),
        backanalysis=read_json(backanalysis_json),
    )
    for item in study.inputs:
        log.info("uncertain %s: %s (config value %g)", item.key, item.distribution.describe(), item.nominal)
    samples = study.sample()
    section = cfg["uncertainty"]
    log.info(
        "%d inputs, %d Sobol base samples: %d model runs over %d drawn elements in %d loading pairs",
        len(study.inputs),
        section["samples"],
        samples.values.shape[0],
        study.model.elements.masses_kg.size,
        study.model.pairs.count,
    )
    runs = samples.values.shape[0]
    progress = Progress("uncertainty", runs, "model runs", runs / 10.0)
    result = propagate(
        study.model, samples, cfg["cave"]["oversize_m"], progress=lambda done, _: progress.update(done)
    )
    sensitivity = sensitivity_table(
        samples, result, study.inputs, section["confidence_level"], section["seed"]
    )
    seconds = time.perf_counter() - started
    deterministic = np.array([psd.passing(read_psd_csv(path)[1]) for path in deterministic_csvs])
    deterministic = deterministic.reshape(len(windows), -1, deterministic.shape[-1])
    write_dataframe_csv(outputs["bands"], band_table(study.model.grid, result))
    bands_csv = outputs.get("drawpoint_bands")  # the DEM cave: the forecast's bands per drawpoint
    if bands_csv:
        bands = drawpoint_bands(study.model, samples, cfg["cave"]["oversize_m"], section["element_bins"])
        write_dataframe_csv(bands_csv, bands)
    statistics = statistics_table(result, samples.band_rows)
    write_dataframe_csv(outputs["statistics"], statistics)
    write_dataframe_csv(outputs["sensitivity"], sensitivity)
    summary = summary_record(
        result,
        samples,
        study.inputs,
        statistics,
        sensitivity,
        deterministic,
        deterministic_stages,
        seconds,
        section,
    )
    summary["xi"] = study.xi_record
    write_json(outputs["summary"], summary)
    for stage, statistic in SENSITIVITY_OUTPUTS:
        top = dominant_inputs(sensitivity, stage, statistic)
        log.info(
            "%s %s dominated by %s",
            stage,
            statistic,
            ", ".join(f"{r.input} ST {r.ST:.3f} ± {r.ST_conf:.3f}" for r in top.itertuples()),
        )
    log.info("uncertainty done in %.1f s: %s", seconds, summary["headline"])
    title = f"{description}: Sobol indices ({section['samples']} base samples)"
    return UncertaintyRun(summary, sensitivity, title)


def xi_backanalysis(
    cfg: Mapping[str, Any],
    windows: Sequence[str],
    histories: str | Path,
    draw_log: str | Path,
    measured_csvs: Sequence[str | Path],
    measured_windows: Sequence[str],
    bounds: Sequence[float],
    fit_with: Sequence[str],
    synthetic: Mapping[str, Any] | None,
    fit_json: str | Path,
    log: logging.Logger,
    xi_b_json: str | Path | None = None,
) -> dict[str, Any]:
    """Rule ``xi_backanalysis`` (paper §4.1, Fig. 6): the joint grid posterior of ξ and the inputs
    ``fit_with`` against the measured drawpoint sievings (``measured_csvs``, one per window of
    ``measured_windows``; docs/backanalysis.md), and beside it the least-squares fit of ξ alone on
    passing that it replaced (for comparison only). Writes and returns the fit (``fit_json``; the
    chart :func:`cavefrag.charts.backanalysis.xi_posterior_chart` draws it); ``synthetic`` is the
    config's synthetic set, whose generating ξ is recorded when every sieving is synthetic."""
    study = UncertaintyStudy.prepare(
        cfg, windows, histories=histories, draw_log=draw_log, xi_b=read_json(xi_b_json)
    )
    priors = {item.key: item for item in study.inputs}
    nuisances = [priors[key] for key in fit_with]
    labels = list(study.model.elements.window_labels)
    measured = [read_measured_psd(path) for path in measured_csvs]
    campaigns = [
        Campaign(labels.index(w), m.sizes_m, m.passing)
        for w, m in zip(measured_windows, measured, strict=True)
    ]
    start = time.perf_counter()
    fit = fit_joint(PredictionGrid.build(study.model, tuple(bounds), nuisances), campaigns)
    elapsed = time.perf_counter() - start
    predict, calls = least_squares_predictor(study.model, campaigns)
    alone = fit_xi(predict, measured, study.model.grid.upper_m, bounds=tuple(bounds))
    result = {
        **fit.to_json(),
        "method": "grid posterior of ξ and measured.fit_with; sieving error on passing, AR(1) between sieves",
        "priors": {item.key: item.distribution.describe() for item in nuisances},
        "least_squares_xi_alone": {
            k: alone.to_json()[k] for k in ("xi", "interval_low", "interval_high", "identifiable", "message")
        },
        "windows": list(measured_windows),
        "measured_files": [file_record(path) for path in measured_csvs],
        "measured_synthetic": [m.synthetic for m in measured],
        "generating_xi": synthetic["xi"] if synthetic and all(m.synthetic for m in measured) else None,
        "wall_time_s": elapsed,
    }
    write_json(fit_json, result)
    log.info("%s; %d model runs in %.1f s", fit.message, fit.predictions, elapsed)
    log.info("least squares on passing, ξ alone (before): %s (%d predictions)", alone.message, calls())
    return result


def knob_labels(study: str) -> dict[str, str]:
    """Axis label (with unit) of every knob of a speed-against-accuracy study."""
    return {knob: spec.label for knob, spec in KNOBS[study].items()}


def speed_accuracy_shear(
    settings: Sequence[Setting],
    histories: Sequence[str | Path],
    hashes: Sequence[str],
    compact_benchmarks: Sequence[str | Path],
    shear_benchmarks: Sequence[str | Path],
    xi: float,
    kn_scale_n_per_m: float,
    normalisation: str,
    budget: Mapping[str, float],
    outputs: Outputs,
    log: logging.Logger,
) -> pd.DataFrame:
    """Rule ``speed_accuracy_shear``: ω̂, slip work and heterogeneity of every setting's shear run
    (its ``history.h5``, keyed by its hash in ``hashes``) against its knob's reference run, and each
    run's wall time from its compaction and shear benchmarks; writes the table (output ``table``,
    returned) and the chart (``chart``)."""
    metrics, totals, walls = [], [], []
    for k, (path, shear_hash) in enumerate(zip(histories, hashes, strict=True)):
        run = StudyRun.read(path, expected_hash=shear_hash)
        figures = shear_metrics(run, xi, kn_scale_n_per_m, normalisation)
        figures |= {"particles": int(run.radius_m.size), "samples": int(run.strain.size)}
        metrics.append(figures)
        totals.append(pd.Series(run.slip_work_j.sum(axis=0), index=run.particle_id))
        walls.append(benchmark_seconds([compact_benchmarks[k], shear_benchmarks[k]]))
        log.info("%s: %s, %.1f s", settings[k].label, figures, walls[-1])
    table = annotate(shear_table(settings, metrics, totals, walls), "shear_cell", budget)
    write_dataframe_csv(outputs["table"], table)
    speed_accuracy_chart(
        table,
        knob_labels("shear_cell"),
        f"Shear cell: ω̂ error / {100 * budget['omega_hat']:g} % against wall time (one knob at a time)",
        outputs["chart"],
    )
    return table


def speed_accuracy_comminution(
    cfg: Mapping[str, Any],
    primary_csv: str | Path,
    histories: str | Path,
    draw_log: str | Path,
    xi_b_json: str | Path | None,
    size_classes: Mapping[str, Any],
    primary_psd: Mapping[str, Any],
    knob_values: Mapping[str, Sequence[float]],
    budget: Mapping[str, float],
    outputs: Outputs,
    log: logging.Logger,
) -> pd.DataFrame:
    """Rule ``speed_accuracy_comminution``: the sieve ratio and energy bins against the finest grid
    and one product per element, on this mine's drawn elements (:func:`comminution_study`); writes the
    table (output ``table``, returned) and the chart (``chart``)."""
    grid, primary = read_psd_csv(primary_csv)
    xi, _ = shear_efficiency(cfg["cave"], read_json(xi_b_json))
    sector = DrawnSector.from_files(histories, draw_log, grid, primary, cfg["mine"], cfg["cave"])
    table = comminution_study(
        element_loading(sector.drawn, sector.void_ratio),
        sector.drawn["mass_kg"].to_numpy(float),
        sector.drawn["window"].to_numpy(),
        len(sector.windows),
        size_classes,
        primary_psd,
        CaveMaterial.from_config(cfg, xi=xi),
        knob_values,
    )
    table = annotate(table, "comminution", budget)
    log.info("%d drawn elements:\n%s", len(sector.drawn), table.to_string())
    write_dataframe_csv(outputs["table"], table)
    speed_accuracy_chart(
        table,
        knob_labels("comminution"),
        f"Comminution of {len(sector.drawn)} drawn elements: drawpoint P50/P80 error / 5 %, passing / 2 pp",
        outputs["chart"],
    )
    return table


__all__ = [
    "UncertaintyRun",
    "knob_labels",
    "speed_accuracy_comminution",
    "speed_accuracy_shear",
    "uncertainty",
    "xi_backanalysis",
]
