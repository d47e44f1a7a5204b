"""Memory a cave run needs, estimated from the config before anything is allocated (docs/design.md §10).

Three parts, summed because Snakemake may run them at once (``--cores`` > 1):

* the DEM: LIGGGHTS's peak resident memory, a base per MPI rank plus a share per element;
* the histories: the streaming :class:`~cavefrag.cave.histories.HistoryAccumulator` (one frame, its
  neighbourhoods and the per-element table of every element that was ever in the sector);
* the products: one chunk of :func:`cavefrag.hybrid.windows.window_products` (n × n breakage matrices
  per element) and the table of drawn elements.

The element counts come from :class:`~cavefrag.cave.setup.CaveSetup` (settled sector at the bulk
solid fraction, plus the elements drawn and replaced at the top). The per-element figures are
measured peaks on this project's decks (named constants below), rounded up.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from cavefrag.cave.history_file import ELEMENT_FIELDS
from cavefrag.cave.setup import CaveSetup
from cavefrag.core.constants import ELEMENT_CHUNK
from cavefrag.core.errors import key_value

GIB = 2.0**30
DEM_BASE_BYTES_PER_RANK = 50.0e6
"""LIGGGHTS 3.8 peak resident memory without elements: measured 43 MB (serial settle of the cave deck,
379 elements, ``os.wait4`` of the process), rounded up."""
DEM_BYTES_PER_ELEMENT = 2.5e3
"""LIGGGHTS peak resident memory per settled element: measured 1.9–2.3 kB (cave settle with 379, 1335,
3310 and 8710 elements; hooke/stiffness with tangential history, rolling friction, stress/atom), rounded
up. The estimate counts :meth:`CaveSetup.expected_elements`, ≈ 1.35 × the DEM's settled count."""
HISTORY_BYTES_PER_ELEMENT = 2.0e3
"""Peak Python allocation of the history accumulator per element of a frame, its table row included:
measured 1.8 kB (tracemalloc, 5 000 and 40 000 elements, 12 neighbours), rounded up."""
TABLE_ROW_OVERHEAD_BYTES = 400.0
"""Per element of the history table besides its float64/int64 fields (``ELEMENT_FIELDS``): the id → row
dict (≈ 100 B) and the copy made while the table grows (the fields once more)."""
PRODUCT_WORDS_PER_CLASS_PAIR = 2.7
"""float64 words per n² per element of a product chunk (the figure of
:data:`cavefrag.comminution.checks.MAX_SIZE_CLASSES`; measured 1.3–1.4 without the size effect)."""
DRAWN_ROW_BYTES = 1.0e3
"""Bytes per drawn element of the drawn-element table (≈ 25 float64 columns in pandas, with copies)."""
PYTHON_BASE_BYTES = 200.0e6
"""Resident memory of the Python process with numpy, scipy, pandas and h5py loaded: measured 125 MB."""
MEMORY_FRACTION = 0.8
"""Largest share of the machine's memory a cave run may need: the OS, Snakemake and the page cache
of the frames being read need the rest."""


@dataclass(frozen=True)
class MemoryEstimate:
    """Bytes a cave run needs (see the module doc), and the counts they come from."""

    elements: int
    elements_sampled: int
    elements_drawn: int
    size_classes: int
    ranks: int
    dem_bytes: float
    history_bytes: float
    product_bytes: float

    @property
    def total_bytes(self) -> float:
        return self.dem_bytes + self.history_bytes + self.product_bytes

    def describe(self) -> str:
        return (
            f"≈ {self.total_bytes / GIB:.3g} GiB for {self.elements:.3g} elements and {self.size_classes} "
            f"size classes (DEM {self.dem_bytes / GIB:.3g}, histories {self.history_bytes / GIB:.3g}, "
            f"products {self.product_bytes / GIB:.3g} GiB)"
        )


def estimate_memory(setup: CaveSetup, size_classes: int, ranks: int = 1) -> MemoryEstimate:
    """The memory a settle + draw + histories + products of ``setup`` needs (module doc); nothing is
    allocated, so an absurd sector is estimated, not built."""
    elements = setup.expected_elements()
    drawn = math.ceil(setup.drawn_kg / setup.element_mass_kg(setup.element_radius_m))
    sampled = elements + drawn  # drawn elements are replaced by caved rock entering at the top
    dem = ranks * DEM_BASE_BYTES_PER_RANK + DEM_BYTES_PER_ELEMENT * elements
    history = PYTHON_BASE_BYTES + HISTORY_BYTES_PER_ELEMENT * elements + table_row_bytes() * drawn
    chunk = min(ELEMENT_CHUNK, max(drawn, 1))
    products = PYTHON_BASE_BYTES + 8.0 * PRODUCT_WORDS_PER_CLASS_PAIR * chunk * size_classes**2
    products += DRAWN_ROW_BYTES * drawn
    return MemoryEstimate(elements, sampled, drawn, size_classes, ranks, dem, history, products)


def drawn_element_bytes() -> float:
    """Bytes each drawn element adds to the estimate: its history-table row and its drawn-table row."""
    return table_row_bytes() + DRAWN_ROW_BYTES


def drawn_capacity_kg(setup: CaveSetup, estimate: MemoryEstimate, machine_bytes: int) -> float:
    """Mass the sector can draw before the run needs more than ``MEMORY_FRACTION`` of
    ``machine_bytes`` (elements of the mean radius; ≤ 0 when the settled sector alone is too big)."""
    fixed = estimate.total_bytes - drawn_element_bytes() * estimate.elements_drawn
    elements = (MEMORY_FRACTION * machine_bytes - fixed) / drawn_element_bytes()
    return elements * setup.element_mass_kg(setup.element_radius_m)


def table_row_bytes() -> float:
    """Bytes per row of the history table: 8 per field word of ``ELEMENT_FIELDS`` + the overhead."""
    words = sum(math.prod(trail) for _, _, trail, _ in ELEMENT_FIELDS.values())
    return 8.0 * words + TABLE_ROW_OVERHEAD_BYTES


def machine_memory_bytes() -> int:
    """Physical memory (``SC_PHYS_PAGES`` × ``SC_PAGE_SIZE``), or a lower cgroup limit (v2 or v1)."""
    total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    for limit in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(limit).read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            total = min(total, int(text))
    return int(total)


def check_memory(estimate: MemoryEstimate, machine_bytes: int, radius_m: float, bottom_m: float) -> None:
    """ValueError naming the key to change (``cave.sector.element_radius_m`` = ``radius_m``, or
    ``size_classes.bottom_m`` = ``bottom_m`` when the products dominate) when ``estimate`` needs more
    than ``MEMORY_FRACTION`` of ``machine_bytes``."""

    if estimate.total_bytes <= MEMORY_FRACTION * machine_bytes:
        return
    if estimate.product_bytes > estimate.dem_bytes + estimate.history_bytes:
        key, advice = key_value("size_classes.bottom_m", bottom_m), "raise size_classes.bottom_m or ratio"
    else:
        key, advice = (
            key_value("cave.sector.element_radius_m", radius_m),
            "use larger elements or a smaller sector",
        )
    raise ValueError(
        f"{key}: the cave run needs {estimate.describe()}, more than {MEMORY_FRACTION:.0%} of the "
        f"{machine_bytes / GIB:.3g} GiB of memory this machine has; {advice}"
    )
