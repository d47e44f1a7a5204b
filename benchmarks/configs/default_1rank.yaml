# The default mine on 1 MPI rank (benchmarks/bench_cave_reproducibility.py): only the rank count differs.
base: ../../config/config.yaml
mine: {name: example_cave_1rank}
cave:
  dem: {ranks: 1}
