# The default mine drawn at half the DEM draw speed (benchmarks/bench_cave_fills.py): event_steps 1600
# against the default 800, same fill. Its difference from the default run is the draw-speed error.
base: ../../config/config.yaml
mine: {name: example_cave_event1600}
cave:
  draw: {event_steps: 1600}
