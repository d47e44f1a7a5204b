"""Cave speed against accuracy: the sector drawpoint PSD of every window of every setting against its
knob's reference draw; the table (CSV) and the chart."""

import time

from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_dataframe_csv
from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.hybrid.rule_params import hybrid_config
from cavefrag.studies.cave_study import cave_table
from cavefrag.studies.settings import KNOBS
from cavefrag.studies.speed_accuracy import annotate, benchmark_seconds, speed_accuracy_chart

log = log_to(snakemake.log[0])
p = snakemake.params
inp = snakemake.input
mine = dict(p.mine) | {"report_months": list(p.report_months)}
cfg = hybrid_config(mine, p.ore, p.cave)
grid, primary = read_psd_csv(inp.primary)
material = CaveMaterial.from_config(cfg)
psds, walls, labels = [], [], []
for k, setting in enumerate(p.settings):
    t0 = time.perf_counter()
    sector = DrawnSector.from_files(inp.histories[k], inp.draw_logs[k], grid, primary, mine, p.cave)
    psds.append(sector.predict(material).sector["drawpoint"])
    predict_s = time.perf_counter() - t0
    chain = [inp.settle_benchmarks[k], inp.draw_benchmarks[k], inp.histories_benchmarks[k]]
    walls.append(benchmark_seconds(chain) + predict_s)
    labels = [w.label for w in sector.windows]
    log.info("%s: %d elements drawn, %.1f s", setting.label, len(sector.drawn), walls[-1])
table = annotate(cave_table(p.settings, grid, labels, psds, walls), "cave", p.budget)
write_dataframe_csv(snakemake.output.table, table)
speed_accuracy_chart(
    table,
    {knob: spec.label for knob, spec in KNOBS["cave"].items()},
    "Cave: drawpoint P50/P80 error / 5 %, passing error / 2 pp (worst window) against wall time",
    snakemake.output.chart,
)
