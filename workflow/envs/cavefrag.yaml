# Conda environment for `snakemake --software-deployment-method conda` (e.g. on a cluster).
# `make run` uses the project's .venv instead; this file lists the same stack.
channels:
  - conda-forge
dependencies:
  - python >=3.10
  - numpy >=1.24
  - scipy >=1.10
  - pandas >=2.0
  - h5py >=3.8
  - matplotlib-base >=3.7
  - meshio >=5.3
  - pyyaml >=6.0
  - jsonschema >=4.17
  - salib >=1.5
  - pip
  - pip:
      - -e ../..
