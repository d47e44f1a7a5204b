"""Attrition fits of both shear-cell studies, ω̂ and ξ_B (paper §3.3)."""

from cavefrag.core.files import file_record, write_json
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.history import read_history
from cavefrag.shear_cell import lab
from cavefrag.shear_cell.breakage_calibration import LabMaterial
from cavefrag.shear_cell.study import StudyRun, fit_table, xi_b_summary

log = log_to(snakemake.log[0])
studies = snakemake.params.studies
runs = {}
for path in snakemake.input.histories:
    arrays, attrs = read_history(path, expected_hash=snakemake.params.config_hash)
    sigma = float(attrs["sigma_n_target_pa"])
    runs[sigma] = StudyRun(
        sigma,
        arrays["strain"],
        arrays["slip_work_j"],
        arrays["radius_m"],
        arrays["mass_kg"],
        float(attrs["kn_n_per_m"]),
    )
plan = [("xi", float(xi), float(studies["study_xi"]["sigma_n_pa"])) for xi in studies["study_xi"]["xi"]]
plan += [
    ("stress", float(studies["study_stress"]["xi"]), float(s)) for s in studies["study_stress"]["sigma_n_pa"]
]
fits, curves = fit_table(runs, plan, snakemake.params.normalisation)
lab_strain, lab_fraction = lab.read_lab_data(snakemake.input.lab)
material = LabMaterial.from_config(snakemake.params.lab_material, snakemake.params.ore)
lab_sigma = float(studies["study_xi"]["sigma_n_pa"])
summary = xi_b_summary(fits, runs, lab_strain, lab_fraction, lab_sigma, material)
calibration = summary["breakage_calibration"]
log.info(
    "xi_B through the breakage model (lab material A = %g %%, b = %g t/kWh, %s): %.4g +- %.2g (%s)",
    material.breakage.a_pct, material.breakage.b_t_per_kwh, material.source,
    calibration["xi_b"], calibration["xi_b_se"], calibration["flag"],
)  # fmt: skip
summary["lab"]["csv"] = file_record(snakemake.input.lab)
log.info("fits:\n%s", fits.to_string())
for _, row in fits[fits.fit_flag != "ok"].iterrows():  # the fits table carries the flag (fit_flag)
    log.warning(
        "%s study, xi = %g, sigma_N = %g Pa: fit flagged %s (decay at end %.3g, relative rms vs work %.3g)",
        row.study, row.xi, row.sigma_n_pa, row.fit_flag, row.decay_at_end, row.relative_rms_vs_work,
    )  # fmt: skip
fits.to_csv(snakemake.output.fits, index=False)
curves.to_csv(snakemake.output.curves, index=False)
write_json(snakemake.output.xi_b, summary)
