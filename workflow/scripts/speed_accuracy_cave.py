"""Cave speed against accuracy: the sector drawpoint PSD of every window of every setting against its
knob's reference draw; the table (CSV) and the chart."""

from cavefrag.core.logsetup import log_to
from cavefrag.studies.cave_study import cave_study_job

log = log_to(snakemake.log[0])
p, inp = snakemake.params, snakemake.input
cave_study_job(
    p.settings,
    inp.primary,
    inp.histories,
    inp.draw_logs,
    (inp.settle_benchmarks, inp.draw_benchmarks, inp.histories_benchmarks),
    mine=p.mine,
    ore=p.ore,
    cave=p.cave,
    report_months=p.report_months,
    budget=p.budget,
    table=snakemake.output.table,
    chart=snakemake.output.chart,
    log=log,
)
