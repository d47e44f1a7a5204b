"""Element histories of a draw (HDF5, streamed frame by frame) and the draw log (CSV)."""

import json
from pathlib import Path

import h5py
import numpy as np

from cavefrag.cave.draw_log import write_draw_log
from cavefrag.cave.elements import build_histories, inertial_numbers
from cavefrag.cave.energy_check import shear_work_against_gravity
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.zones import ZoneThresholds
from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
setup = CaveSetup.from_config(snakemake.params.settle, snakemake.params.draw)
zones = snakemake.params.zones
thresholds = ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"])
draw = json.loads(Path(snakemake.input.draw).read_text())
log_table, table, steps = build_histories(
    setup,
    Path(snakemake.input.draw).parent,
    snakemake.output.histories,
    thresholds,
    zones["strain_neighbours"],
    snakemake.params.config_hash,
    strain_interval_months=zones["strain_interval_months"],
)
write_draw_log(snakemake.output.draw_log, log_table)
ids = set(table["id"].tolist())
drawn_ids = log_table.table["id"].tolist()
summary = {
    "frames": len(steps),
    "elements_sampled": len(ids),
    "elements_drawn": len(drawn_ids),
    "drawn_ids_unique": len(set(drawn_ids)) == len(drawn_ids),
    "drawn_ids_in_histories": all(i in ids for i in drawn_ids),
    "drawn_kg": log_table.total_kg,
    "drawn_kg_liggghts": draw["drawn_kg_liggghts"],
    "inertial_number_shearing": inertial_numbers(snakemake.output.histories, steps, setup, thresholds),
    "timestep_s": setup.timestep_s,
    "timestep_fraction_of_critical": {k: setup.timestep_s / v for k, v in setup.time_limits_s().items()},
    "atom_steps_per_s": draw["atom_steps_per_s"],
    "draw_wall_time_s": draw["wall_time_s"],
}
with h5py.File(snakemake.output.histories, "r") as h5:
    solid_fraction = float(h5.attrs["solid_fraction"])
summary["energy_bound"] = shear_work_against_gravity(table, solid_fraction, np.isin(table["id"], drawn_ids))
log.info("histories: %s", summary)
write_json(snakemake.output.summary, summary)
