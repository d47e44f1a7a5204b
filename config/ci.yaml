# CI-sized OVERLAY on the default mine, for tests on 2 cores. Not a mine on its own: give it after
# the base file, which Snakemake (and cavefrag.config.load_config) merge in order, later file wins:
#   snakemake --cores 2 --configfile config/config.yaml config/ci.yaml
# Only the keys below differ from config/config.yaml: a coarser size grid and a small shear cell.
mine:
  name: ci
  description: "CI-sized overlay of the default example mine"

size_classes:
  bottom_m: 1.0e-3
  ratio: 2.0

shear_cell:           # few particles, short strain, quick compaction
  particles: 300
  length_x_m: 0.008
  length_y_m: 0.006
  strain_target: 2.0
  settle_steps: 5000
  ramp_steps: 3000
  hold_steps: 6000
