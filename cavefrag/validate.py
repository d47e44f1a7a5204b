"""Check mine config files from the command line: ``python -m cavefrag.validate FILE [OVERLAY …]``.

Prints the validated mine name, or the one-line error naming the key and value, and exits 1. The
Makefile runs it before Snakemake, whose own YAML reader would show a traceback for a file that is
not UTF-8 (it reads ``--configfile`` before the workflow's validation can run). For a DEM cave it
also prints what the cave DEM will cost: elements, memory (:mod:`cavefrag.cave.memory`) and LIGGGHTS
time on the config's ranks (:mod:`cavefrag.cave.cost`), for the mine's draw and for its isolated-draw
calibration.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from typing import Any

from cavefrag.cave.cost import estimate_dem_cost
from cavefrag.cave.isolated_draw import isolated_draw_params
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.memory import estimate_memory
from cavefrag.cave.schedule_csv import KG_PER_T, ScheduleRow, params_rows
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution.checks import size_class_count
from cavefrag.config import ConfigError, load_config


def cave_cost_lines(cfg: Mapping[str, Any]) -> list[str]:
    """What the cave DEM of a validated config costs (empty for a nominal cave)."""
    if cfg["cave"]["loading"] != "dem":
        return []

    ranks = int(cfg["cave"]["dem"]["ranks"])
    draw = draw_params(cfg)
    setup = CaveSetup.from_config(settle_params(cfg), draw)
    iso = isolated_draw_params(cfg)
    calibration = CaveSetup.from_config(iso["settle"], iso["draw"])
    memory = estimate_memory(setup, size_class_count(cfg["size_classes"]), ranks)
    return [
        f"cave DEM: {setup.geometry.drawpoints_x} x {setup.geometry.drawpoints_y} drawpoints, R = "
        f"{setup.element_radius_m:g} m, {setup.draw_months:.3g} months drawn (warm-up included)",
        f"  memory {memory.describe()}",
        f"  time {estimate_dem_cost(setup, ranks).describe()}",
        f"  isolated-draw calibration {estimate_dem_cost(calibration, ranks).describe()}",
        "  (times at 1.0e6 atom-steps/s per rank: within about a factor 2 on this project's runs)",
        *schedule_lines(params_rows(draw), setup),
    ]


def schedule_lines(rows: list[ScheduleRow], setup: CaveSetup) -> list[str]:
    """The schedule's size and a warning for periods smaller than one extraction (empty without one)."""
    if not rows:
        return []
    quantum_t = setup.extraction_zone_kg / KG_PER_T
    small = [r for r in rows if 0.0 < r.tonnes < quantum_t]
    lines = [
        f"  schedule {setup.schedule.source}: {len(rows)} periods of {setup.geometry.n_drawpoints} "
        f"drawpoint(s); an extraction draws about {quantum_t:.3g} t at a drawpoint"
    ]
    if small:
        lines.append(
            f"  warning: {len(small)} period(s) plan less than one extraction (e.g. row {small[0].row}, "
            f"{small[0].tonnes:g} t): their tonnes are kept within one element, but their ore comes "
            "in one extraction that may fall outside the period"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    paths = sys.argv[1:] if argv is None else argv
    if not paths:
        print("usage: python -m cavefrag.validate config/config.yaml [overlay.yaml …]", file=sys.stderr)
        return 2
    try:
        cfg = load_config(*paths)
    except ConfigError as exc:
        print(f"config error: {exc}", file=sys.stderr)
        return 1
    print(f"config ok: mine {cfg['mine']['name']!r} from {' + '.join(paths)}")
    for line in cave_cost_lines(cfg):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
