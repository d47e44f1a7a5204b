"""Uncertainty bands and Sobol sensitivity of the forecasts, the DEM element histories fixed."""

import json
import time
from pathlib import Path

import numpy as np

from cavefrag.charts.sensitivity import sensitivity_chart
from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_dataframe_csv, write_json
from cavefrag.core.logsetup import log_to
from cavefrag.core.progress import Progress
from cavefrag.studies.uncertainty.propagation import propagate
from cavefrag.studies.uncertainty.study import (
    SENSITIVITY_OUTPUTS,
    UncertaintyStudy,
    band_table,
    dominant_inputs,
    model_config,
    sensitivity_table,
    statistics_table,
    summary_record,
)

log = log_to(snakemake.log[0])
params, given = snakemake.params, snakemake.input
cfg = model_config(params)


def read_json(name):
    return json.loads(Path(given[name]).read_text()) if given.get(name) else None


started = time.perf_counter()
study = UncertaintyStudy.prepare(
    cfg,
    params.windows,
    histories=given.get("histories"),
    draw_log=given.get("draw_log"),
    xi_b=read_json("xi_b"),
    backanalysis=read_json("xi_backanalysis"),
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
sensitivity = sensitivity_table(samples, result, study.inputs, section["confidence_level"], section["seed"])
seconds = time.perf_counter() - started
n_windows = len(params.windows)
deterministic = np.array([psd.passing(read_psd_csv(path)[1]) for path in given.deterministic])
deterministic = deterministic.reshape(n_windows, -1, deterministic.shape[-1])
write_dataframe_csv(snakemake.output.bands, band_table(study.model.grid, result))
statistics = statistics_table(result, samples.band_rows)
write_dataframe_csv(snakemake.output.statistics, statistics)
write_dataframe_csv(snakemake.output.sensitivity, sensitivity)
summary = summary_record(
    result,
    samples,
    study.inputs,
    statistics,
    sensitivity,
    deterministic,
    params.deterministic_stages,
    seconds,
    section,
)
summary["xi"] = study.xi_record
write_json(snakemake.output.summary, summary)
sensitivity_chart(
    sensitivity,
    snakemake.output.chart,
    title=f"{params.description}: Sobol indices ({section['samples']} base samples)",
)
for stage, statistic in SENSITIVITY_OUTPUTS:
    top = dominant_inputs(sensitivity, stage, statistic)
    log.info(
        "%s %s dominated by %s",
        stage,
        statistic,
        ", ".join(f"{r.input} ST {r.ST:.3f} ± {r.ST_conf:.3f}" for r in top.itertuples()),
    )
log.info("uncertainty done in %.1f s: %s", seconds, summary["headline"])
