# The default mine with another fill seed (benchmarks/bench_cave_reproducibility.py, bench_cave_fills.py): a second
# realisation of the same sector, for the scatter between fills.
base: ../../config/config.yaml
mine: {name: example_cave_seed2}
cave:
  dem: {seed: 20232}
