# The default mine with a third fill seed (benchmarks/bench_cave_fills.py): another realisation of the
# same sector, for the scatter between fills.
base: ../../config/config.yaml
mine: {name: example_cave_seed3}
cave:
  dem: {seed: 30323}
