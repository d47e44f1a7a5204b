# The speed_accuracy studies of docs/speed_accuracy.md as they ran (2026-12-14), around the defaults of
# that day: `snakemake speed_accuracy --configfile config/speed_accuracy_as_run.yaml` reproduces them.
base: config.yaml
numerics: {rayleigh_fraction: 0.2}
shear_cell: {sample_every_steps: 50, strain_target: 25.0}
cave:
  draw: {event_steps: 400}
speed_accuracy:
  shear_cell:
    particles: [500, 1000, 3000]
    timestep_fraction: [0.2, 0.15, 0.05]
    sample_every_steps: [25, 100, 200]
    strain_target: [6.25, 12.5, 50.0]
    kn_n_per_m: [375.0, 750.0, 3000.0, 6000.0]
  cave:
    element_radius_m: [1.0]
    event_steps: [100, 800, 1600]
