"""Charts of the shear-cell studies: ⟨M⟩(Γ) with fits and the lab curve; ω̂ and ξ_B against σ_N."""

import json
from pathlib import Path

import pandas as pd

from cavefrag.charts.shear_cell import attrition_vs_strain_chart, stress_study_chart
from cavefrag.core.logsetup import log_to
from cavefrag.shear_cell import lab

log = log_to(snakemake.log[0])
curves = pd.read_csv(snakemake.input.curves)
summary = json.loads(Path(snakemake.input.xi_b).read_text())
lab_data = lab.read_lab_data(snakemake.input.lab)
attrition_vs_strain_chart(curves[curves.study == "xi"], lab_data, summary, snakemake.output.attrition)
stress_study_chart(summary, snakemake.output.stress)
log.info("charts written")
