# Two-command set-up: `make run` (default workflow) and `make test` (test suite).
# Each installs what is missing (Debian liggghts + OpenMPI, a .venv with cavefrag) and skips
# installation quickly when everything is already there.
SHELL := /bin/bash
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.cavefrag-installed
CORES ?= all
# test workers (pytest-xdist): whole test files go to one worker, so a file's fixtures run once
TEST_WORKERS ?= auto
# a mine file (or an overlay with base:), or files merged in order: make run CONFIG="a.yaml b.yaml"
CONFIG ?= config/config.yaml
REPORT ?= results/report.html
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT_PACKAGES := liggghts openmpi-bin python3-venv python3-pip

.PHONY: run schedule test test-fast lint report system setup clean

run: setup
	$(BIN)/python -m cavefrag.validate $(CONFIG)
	$(BIN)/snakemake --cores $(CORES) --configfile $(CONFIG)

# The 36-month example drawn by a production schedule (docs/schedule.md §4), with its own wall time.
schedule: setup
	$(MAKE) run CONFIG=config/mines/scheduled_panel.yaml

test: setup
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

# The fast loop while editing: unit tests only (no LIGGGHTS, no Snakemake, none marked slow).
test-fast: setup
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile -m "not liggghts and not workflow and not slow"

lint: setup
	$(BIN)/ruff check .
	$(BIN)/snakefmt --check Snakefile workflow/
	$(BIN)/snakemake --lint

# The self-contained HTML report of the finished run of CONFIG (every chart with its caption).
report: setup
	$(BIN)/snakemake --configfile $(CONFIG) --report $(REPORT)

setup: system $(STAMP)

# Debian packages, installed only when a needed command is missing.
system:
	@if ! command -v liggghts >/dev/null || ! command -v mpirun >/dev/null \
	    || ! python3 -c 'import ensurepip, venv' 2>/dev/null; then \
	  echo "installing Debian packages: $(APT_PACKAGES)"; \
	  $(SUDO) apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q $(APT_PACKAGES); \
	fi

$(STAMP): pyproject.toml
	[ -x $(BIN)/python ] || python3 -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(STAMP)

clean:
	rm -rf results logs .snakemake
