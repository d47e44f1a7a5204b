"""`cave.loading: nominal` quick look: one nominal path for all ore (not the hybrid method), every window."""

from cavefrag.comminution.compression import predicted_relative_breakage, relative_breakage
from cavefrag.comminution.energy import kwh_per_t_from_j_per_kg
from cavefrag.comminution.psd_table import read_psd_csv, write_psd_csv
from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.products import CaveMaterial, cave_products, nominal_loading, specific_energies
from cavefrag.hybrid.rule_params import hybrid_config

log = log_to(snakemake.log[0])
cfg = hybrid_config(snakemake.params.mine, snakemake.params.ore, snakemake.params.cave)
grid, primary = read_psd_csv(snakemake.input.primary)
material = CaveMaterial.from_config(cfg)
loading = nominal_loading(cfg["cave"])
log.warning("cave.loading = nominal: one quick-look path for all ore, not DEM element histories")
products = cave_products(grid, primary, loading, material)
contrast = cave_products(grid, primary, loading, CaveMaterial.from_config(cfg, xi=1.0))
for label in snakemake.params.windows:
    for stage in CAVE_STAGES:
        write_psd_csv(snakemake.output[f"{stage}_{label}"], grid, products[stage][0])
    write_psd_csv(snakemake.output[f"xi1_{label}"], grid, contrast["drawpoint"][0])

impact_j_kg, shear_j_kg = (float(e[0]) for e in specific_energies(loading, material))
predicted_br = float(
    predicted_relative_breakage(loading.octahedral_stress_pa, loading.void_ratio, material.hardin)[0]
)
achieved_br = float(relative_breakage(grid, products["cave_shear"][0], products["drawpoint"][0]))
if achieved_br < predicted_br - 1e-9:
    log.warning(
        "Hardin B_r %.4f predicted but the fractal limit (D = %.2f) allows only %.4f",
        predicted_br,
        material.fractal_dimension,
        achieved_br,
    )
write_json(
    snakemake.output.energies,
    {
        "source": "nominal quick look (config cave.nominal), the same for every window",
        "impact_specific_energy_j_per_kg": impact_j_kg,
        "impact_specific_energy_kwh_per_t": float(kwh_per_t_from_j_per_kg(impact_j_kg)),
        "shear_specific_energy_j_per_kg": shear_j_kg,
        "shear_specific_energy_kwh_per_t": float(kwh_per_t_from_j_per_kg(shear_j_kg)),
        "bulk_density_kg_m3": material.bulk_density_kg_m3,
        "octahedral_stress_pa": float(loading.octahedral_stress_pa[0]),
        "hardin_predicted_relative_breakage": predicted_br,
        "hardin_achieved_relative_breakage": achieved_br,
        "fractal_dimension": material.fractal_dimension,
    },
)
log.info("impact %.1f J/kg, shear %.1f J/kg", impact_j_kg, shear_j_kg)
