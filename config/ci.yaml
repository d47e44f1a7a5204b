# CI-sized OVERLAY on the default mine, for tests on 2 cores: `base` names the file it overlays
# (relative to this folder); its keys are read first and the keys below replace them (sections
# merge key by key, lists are replaced whole), in Snakemake and in cavefrag.config.load_config:
#   snakemake --cores 2 --configfile config/ci.yaml
# Only these keys differ from config/config.yaml: a coarser size grid, a small shear cell, and a
# one-drawpoint sector with a 60 m column drawn for 2 months (after the one-column warm-up, 3.1 months).
base: config.yaml

mine:
  name: ci
  description: "CI-sized overlay of the default example mine"
  report_months: [1.0, 2.0]

size_classes:
  bottom_m: 1.0e-3
  ratio: 2.0

shear_cell:           # few particles, short strain, quick compaction
  particles: 300
  length_x_m: 0.008
  length_y_m: 0.006
  strain_target: 2.0
  sample_every_steps: 50   # the tests fit ⟨M⟩ over Γ = 2: keep ~160 samples (the default 200 gives 40)
  settle_steps: 5000
  ramp_steps: 3000
  hold_steps: 6000

cave:
  sector: {drawpoints_x: 1, drawpoints_y: 1, column_height_m: 60.0}
  dem: {settle_s: 30.0, ranks: 1}
  zones: {strain_interval_months: 0.25}

speed_accuracy:       # `snakemake speed_accuracy --configfile config/ci.yaml`: two values a knob, tiny runs
  shear_cell: {particles: [150], timestep_fraction: [0.05], sample_every_steps: [25], strain_target: [1.0], kn_n_per_m: [3000.0]}
  cave:
    sector: {column_height_m: 30.0}
    report_months: [0.5, 1.0]
    element_radius_m: [1.25]
    event_steps: [200]
    sample_every_events: [2]
    strain_interval_months: [0.5]
    column_height_m: [40.0]
  comminution: {size_ratio: [2.8284271247461903], energy_bins: [8, 64]}

uncertainty: {samples: 32, element_bins: 16}   # the default mine's inputs, few samples
