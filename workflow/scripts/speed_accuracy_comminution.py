"""Comminution speed against accuracy on this mine's cave histories: the sieve ratio and energy bins
against the finest grid and one product per element; the table (CSV) and the chart."""

import json
from pathlib import Path

from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_dataframe_csv
from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.hybrid.rule_params import hybrid_config
from cavefrag.hybrid.windows import element_loading, shear_efficiency
from cavefrag.studies.comminution_study import comminution_study
from cavefrag.studies.settings import KNOBS
from cavefrag.studies.speed_accuracy import annotate, speed_accuracy_chart

log = log_to(snakemake.log[0])
p = snakemake.params
cfg = hybrid_config(p.mine, p.ore, p.cave)
grid, primary = read_psd_csv(snakemake.input.primary)
xi_b = json.loads(Path(snakemake.input.xi_b).read_text()) if snakemake.input.get("xi_b") else None
xi, _ = shear_efficiency(cfg["cave"], xi_b)
sector = DrawnSector.from_files(
    snakemake.input.histories, snakemake.input.draw_log, grid, primary, p.mine, p.cave
)
table = comminution_study(
    element_loading(sector.drawn, sector.void_ratio),
    sector.drawn["mass_kg"].to_numpy(float),
    sector.drawn["window"].to_numpy(),
    len(sector.windows),
    p.size_classes,
    p.primary_psd,
    CaveMaterial.from_config(cfg, xi=xi),
    p.knob_values,
)
table = annotate(table, "comminution", p.budget)
log.info("%d drawn elements:\n%s", len(sector.drawn), table.to_string())
write_dataframe_csv(snakemake.output.table, table)
speed_accuracy_chart(
    table,
    {knob: spec.label for knob, spec in KNOBS["comminution"].items()},
    f"Comminution of {len(sector.drawn)} drawn elements: drawpoint P50/P80 error / 5 %, passing / 2 pp",
    snakemake.output.chart,
)
