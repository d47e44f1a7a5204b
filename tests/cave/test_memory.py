"""The memory estimate of a cave run (cavefrag.cave.memory): an element or size-class count past the
machine's memory is refused at validation, naming the key of the largest part, without allocating it (the
stability cases, docs/design.md §10)."""

from __future__ import annotations

import dataclasses
import os
import tracemalloc
from pathlib import Path

import pytest

from cavefrag.cave import memory
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution.checks import size_class_count
from cavefrag.config import ConfigError, load_config, validate_config

REPO = Path(__file__).resolve().parents[2]


def config_with(**sector) -> dict:
    cfg = load_config(REPO / "config" / "config.yaml")
    cfg["cave"]["sector"].update(sector)
    return cfg


def estimate_of(cfg: dict) -> memory.MemoryEstimate:
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    return memory.estimate_memory(setup, size_class_count(cfg["size_classes"]), cfg["cave"]["dem"]["ranks"])


def test_an_absurd_sector_is_refused_at_validation_with_the_estimate_and_nothing_allocated():
    absurd = config_with(drawpoints_x=8, drawpoints_y=8, spacing_x_m=60.0, spacing_y_m=60.0,
                         column_height_m=600.0, element_radius_m=0.2)  # fmt: skip
    tracemalloc.start()
    with pytest.raises(ConfigError) as error:
        validate_config(absurd)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    text = str(error.value)
    assert "\n" not in text
    assert text.startswith("config key 'cave.sector.element_radius_m' = 0.2: the cave run needs ≈ ")
    assert "GiB for 2.53e+09 elements" in text and "GiB of memory this machine has" in text
    assert peak < 100e6  # counted, not allocated (the run would need ≈ 1e4 GiB)


def test_the_memory_estimate_scales_with_the_elements_and_the_size_classes():
    default = estimate_of(config_with())
    finer = estimate_of(config_with(element_radius_m=0.75))
    assert default.total_bytes < 2 * memory.GIB  # the default sector fits a laptop
    validate_config(config_with())  # and passes validation here
    ratio = (finer.elements) / default.elements
    assert 7.0 < ratio < 9.0  # half the radius, 8 × the elements
    base = default.ranks * memory.DEM_BASE_BYTES_PER_RANK
    assert (finer.dem_bytes - base) / (default.dem_bytes - base) == pytest.approx(ratio, rel=0.01)
    many = memory.estimate_memory(CaveSetup.from_config(*_params(config_with())), 200)
    assert many.product_bytes > 1.5e9  # 2048 elements × 2.7 × 200² float64 per chunk


def _params(cfg: dict) -> tuple:
    return settle_params(cfg), draw_params(cfg)


def test_check_memory_names_the_key_of_the_largest_part():
    default = estimate_of(config_with())
    memory.check_memory(default, 8 * 2**30, 1.5, 1e-4)  # 8 GiB machine: fits
    with pytest.raises(ValueError, match=r"^config key 'cave.sector.element_radius_m' = 1.5: .* 0.25 GiB"):
        memory.check_memory(default, 2**28, 1.5, 1e-4)
    many = memory.estimate_memory(CaveSetup.from_config(*_params(config_with())), 200)
    with pytest.raises(ValueError, match=r"^config key 'size_classes.bottom_m' = 1e-05: .*200 size classes"):
        memory.check_memory(many, 2**30, 1.5, 1e-5)


def test_the_machine_memory_is_the_physical_memory_or_a_lower_limit():
    physical = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert 0 < memory.machine_memory_bytes() <= physical


def test_the_drawn_capacity_is_the_draw_at_which_the_estimate_reaches_the_machines_share():
    """A draw of exactly the capacity needs MEMORY_FRACTION of the machine (within one element)."""
    cfg = load_config(REPO / "config" / "config.yaml")
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    classes = size_class_count(cfg["size_classes"])
    machine = 4 * 2**30
    capacity_kg = memory.drawn_capacity_kg(setup, memory.estimate_memory(setup, classes), machine)
    rate = setup.schedule.plans[0].rates_kg_per_month[0]  # one drawpoint at a constant rate
    at_capacity = dataclasses.replace(setup, draw_months=capacity_kg / rate)
    assert at_capacity.drawn_kg == pytest.approx(capacity_kg, rel=1e-12)
    total = memory.estimate_memory(at_capacity, classes).total_bytes
    assert abs(total - memory.MEMORY_FRACTION * machine) <= memory.drawn_element_bytes()
