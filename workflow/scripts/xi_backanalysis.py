"""Back-analysis of ξ against measured drawpoint PSDs (paper §4.1, Fig. 6): the joint grid posterior
of ξ and the inputs in measured.fit_with (docs/backanalysis.md), and beside it the least-squares fit
of ξ alone on passing that it replaced (for comparison only)."""

import json
import time
from pathlib import Path

from cavefrag.charts.backanalysis import xi_posterior_chart
from cavefrag.core.files import file_record, write_json
from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.backanalysis import fit_xi
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.studies.joint_backanalysis import fit_joint
from cavefrag.studies.joint_predictions import Campaign, PredictionGrid, least_squares_predictor
from cavefrag.studies.uncertainty.study import UncertaintyStudy, model_config

log = log_to(snakemake.log[0])
params, given = snakemake.params, snakemake.input
cfg = model_config(params)
xi_b = json.loads(Path(given["xi_b"]).read_text()) if given.get("xi_b") else None
study = UncertaintyStudy.prepare(
    cfg, params.windows, histories=given.histories, draw_log=given.draw_log, xi_b=xi_b
)
priors = {item.key: item for item in study.inputs}
nuisances = [priors[key] for key in params.fit_with]
labels = list(study.model.elements.window_labels)
measured = [read_measured_psd(path) for path in given.measured]
campaigns = [
    Campaign(labels.index(w), m.sizes_m, m.passing)
    for w, m in zip(params.measured_windows, measured, strict=True)
]
start = time.perf_counter()
fit = fit_joint(PredictionGrid.build(study.model, tuple(params.bounds), nuisances), campaigns)
elapsed = time.perf_counter() - start
predict, calls = least_squares_predictor(study.model, campaigns)
alone = fit_xi(predict, measured, study.model.grid.upper_m, bounds=tuple(params.bounds))
synthetic = params.synthetic
result = {
    **fit.to_json(),
    "method": "grid posterior of ξ and measured.fit_with; sieving error on passing, AR(1) between sieves",
    "priors": {item.key: item.distribution.describe() for item in nuisances},
    "least_squares_xi_alone": {
        k: alone.to_json()[k] for k in ("xi", "interval_low", "interval_high", "identifiable", "message")
    },
    "windows": list(params.measured_windows),
    "measured_files": [file_record(path) for path in given.measured],
    "measured_synthetic": [m.synthetic for m in measured],
    "generating_xi": synthetic["xi"] if synthetic and all(m.synthetic for m in measured) else None,
    "wall_time_s": elapsed,
}
write_json(snakemake.output.fit, result)
xi_posterior_chart(result, snakemake.output.chart)
log.info("%s; %d model runs in %.1f s", fit.message, fit.predictions, elapsed)
log.info("least squares on passing, ξ alone (before): %s (%d predictions)", alone.message, calls())
