"""Shear-cell speed against accuracy: ω̂, slip work and heterogeneity of every setting against its
knob's reference run; the table (CSV) and the chart."""

import pandas as pd

from cavefrag.core.files import write_dataframe_csv
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.history import read_history
from cavefrag.shear_cell.study import StudyRun
from cavefrag.studies.settings import KNOBS
from cavefrag.studies.shear_study import shear_metrics, shear_table
from cavefrag.studies.speed_accuracy import annotate, benchmark_seconds, speed_accuracy_chart

log = log_to(snakemake.log[0])
p = snakemake.params
metrics, totals, walls = [], [], []
for k, (path, shear_hash) in enumerate(zip(snakemake.input.histories, p.hashes, strict=True)):
    arrays, attrs = read_history(path, expected_hash=shear_hash)
    run = StudyRun(
        float(attrs["sigma_n_target_pa"]),
        arrays["strain"],
        arrays["slip_work_j"],
        arrays["radius_m"],
        arrays["mass_kg"],
        float(attrs["kn_n_per_m"]),
    )
    figures = shear_metrics(run, p.xi, p.kn_scale_n_per_m, p.normalisation)
    figures |= {"particles": int(run.radius_m.size), "samples": int(run.strain.size)}
    metrics.append(figures)
    totals.append(pd.Series(run.slip_work_j.sum(axis=0), index=arrays["particle_id"]))
    walls.append(
        benchmark_seconds([snakemake.input.compact_benchmarks[k], snakemake.input.shear_benchmarks[k]])
    )
    log.info("%s: %s, %.1f s", p.settings[k].label, figures, walls[-1])
table = annotate(shear_table(p.settings, metrics, totals, walls), "shear_cell", p.budget)
write_dataframe_csv(snakemake.output.table, table)
labels = {knob: spec.label for knob, spec in KNOBS["shear_cell"].items()}
speed_accuracy_chart(
    table,
    labels,
    f"Shear cell: ω̂ error / {100 * p.budget['omega_hat']:g} % against wall time (one knob at a time)",
    snakemake.output.chart,
)
