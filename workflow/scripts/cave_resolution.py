"""What the cave DEM resolves of the mine's layout (IMZ width against the field rule, stagnant zones),
the `resolution` block of summary.json, and the IMZ-width chart."""

import json

import numpy as np
import pandas as pd

from cavefrag.cave.history_file import read_element_table
from cavefrag.cave.resolution import compression_by_zone, resolution_block, stagnant_share
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.zones import ZONES
from cavefrag.charts.imz import imz_width_chart
from cavefrag.comminution import psd
from cavefrag.comminution.compression import HardinParameters, void_ratio_from_porosity
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
calibration = json.loads(open(snakemake.input.calibration).read())
setup = CaveSetup.from_config(snakemake.params.settle)
g = setup.geometry
elements = read_element_table(snakemake.input.histories)
grid, primary = read_psd_csv(snakemake.input.primary)
block = resolution_block(
    calibration,
    spacing_m=min(g.spacing_x_m, g.spacing_y_m),
    boundary=setup.boundary,
    element_radius_m=setup.element_radius_m,
    dem_opening_m=g.opening_m,
    mine_opening_m=setup.mine_opening_m,
    primary_d50_m=psd.summary_statistics(grid, primary)["p50_m"],
    stagnant=stagnant_share(elements["mass_kg"], {f"months_{z}": elements[f"months_{z}"] for z in ZONES}),
)
drawn = pd.read_csv(snakemake.input.drawn)
void_ratio = void_ratio_from_porosity(snakemake.params.bulk_porosity)
hardin = HardinParameters.from_config(snakemake.params.hardin)
block["compression"] = {  # the drawn product, and every element that was in the sector (drawn or not)
    name: compression_by_zone(
        np.asarray(source["mass_kg"]),
        {f"months_{z}": np.asarray(source[f"months_{z}"]) for z in ZONES},
        np.maximum(np.asarray(source["max_interval_mean_stress_pa"]), 0.0),
        void_ratio,
        hardin,
    )
    for name, source in (("drawn", drawn), ("sector", elements))
}
log.info("compression by zone (drawn; every element of the sector): %s", block["compression"])
for row in block["imz_width"]:
    log.info(
        "IMZ width %g m above the apex: DEM %g m, rule %g m (element d) and %g m (mine d50): ratio %g and %g",
        row["height_above_apex_m"],
        row["dem_m"],
        row["rule_element_m"],
        row["rule_d50_m"],
        row["ratio_to_rule_element"],
        row["ratio_to_rule_d50"],
    )
log.info(
    "stagnant share %.3f (stagnant zones: %s); resolvable spacing %g m, layout %g m",
    block["stagnant_share"],
    block["stagnant_zones"],
    block["resolvable_spacing_m"],
    block["spacing_m"],
)
for warning in block["warnings"]:
    log.warning("resolution: %s", warning)
write_json(snakemake.output.resolution, block)
imz_width_chart(calibration, block, snakemake.output.chart)
