"""Resolution of the cave DEM where the shear happens: IMZ width, shear work and drawpoint P50 against
element radius and contact law, on an isolated single-drawpoint sector, against their cost.

    .venv/bin/python benchmarks/bench_cave_resolution.py [--cases R1.5 R1.0 R0.75 R1.5:rf0.3 ...]
        [--ranks 2] [--workdir /tmp/cave_resolution] [--reuse]

A case is ``R<radius>`` with optional fields ``:rf<rolling friction>``, ``:mu<friction>``,
``:es<event_steps>`` (the defaults are the default mine's 0.1, 0.6 and 800), ``:L<sector side, m>`` and
``:H<column height, m>`` (defaults ``SIDE_M`` and ``COLUMN_M``; ``L40:H60`` is the workflow's
isolated-draw calibration sector). Every case is the default mine (config/config.yaml) with one drawpoint
in a walled square sector over the default 12 m drawbell, the mine's 4.5 m opening widened only as far as
the elements force (3 largest-element diameters), settled for ``SETTLE_S``, drawn without warm-up for
``REPORT_MONTHS[-1]`` months (two windows), a frame at every event, on ``--ranks`` MPI ranks. From each draw:

* the IMZ: B and H0 of σ² = 2B(H − H0) and the width at 6/12/18 m above the apex, by the same
  measurement as the workflow's calibration (:func:`cavefrag.cave.isolated_draw.measure`; the sector is
  isolated itself);
* the element histories (the workflow's strain and zone settings) and the hybrid drawpoint PSD per
  window at the mine's ξ, ore and air gap: P50 and P80;
* the shear work the hybrid uses: the drawn elements' mean slip work per kg (J/kg) and the draw's energy
  budget slip total;
* the cost: settle, draw and histories wall seconds, and the elements.

Writes ``benchmarks/results/cave_resolution.csv`` and ``cave_resolution.png`` (IMZ width at 12 m above the
apex and window-2 drawpoint P50 against wall time, with the field rule's width for the mine's d50).
This is a measurement: nothing is asserted.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from cavefrag.cave import imz
from cavefrag.cave.draw_log import write_draw_log
from cavefrag.cave.elements import build_histories
from cavefrag.cave.isolated_draw import measure, read_frames
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.resolution import REPORT_HEIGHTS_M
from cavefrag.cave.runs import HangUpError, SettleError, run_draw, run_settle
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.zones import ZoneThresholds
from cavefrag.comminution import psd
from cavefrag.config import load_config, validate_config
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial

HERE = Path(__file__).resolve().parent
SIDE_M = 30.0
COLUMN_M = 40.0
SETTLE_S = 30.0
REPORT_MONTHS = (0.75, 1.5)
CASES = ("R1.5", "R1.0", "R0.75")


def case_config(spec: str) -> dict:
    """The default mine with the case's isolated sector, radius and contact law (validated)."""
    fields = {}
    for part in spec.split(":"):
        key = part[:2] if part[:2] in ("rf", "mu", "es") else part[:1]
        if key not in ("rf", "mu", "es", "R", "L", "H"):
            raise SystemExit(f"case {spec!r}: unknown field {part!r}")
        fields[key] = float(part[len(key) :])
    cfg = copy.deepcopy(load_config(HERE.parent / "config" / "config.yaml"))
    cfg["cave"]["sector"].update(
        drawpoints_x=1,
        drawpoints_y=1,
        spacing_x_m=fields.get("L", SIDE_M),
        spacing_y_m=fields.get("L", SIDE_M),
        column_height_m=fields.get("H", COLUMN_M),
        boundary="walls",
        element_radius_m=fields["R"],
    )
    cfg["cave"]["dem"]["settle_s"] = SETTLE_S
    if "rf" in fields:
        cfg["cave"]["dem"]["rolling_friction"] = fields["rf"]
    if "mu" in fields:
        cfg["cave"]["dem"]["friction"] = fields["mu"]
    cfg["cave"]["draw"].update(sample_every_events=1, warm_up_columns=0.0)
    if "es" in fields:
        cfg["cave"]["draw"]["event_steps"] = int(fields["es"])
    cfg["mine"]["report_months"] = list(REPORT_MONTHS)
    return validate_config(cfg)


def run_case(spec: str, root: Path, ranks: int, reuse: bool) -> dict:
    cfg = case_config(spec)
    setup = CaveSetup.from_config(settle_params(cfg), draw_params(cfg))
    work = root / spec.replace(":", "_")
    stored = work / "result.json"
    key = json.dumps({"settle": settle_params(cfg), "draw": draw_params(cfg), "ranks": ranks}, sort_keys=True)
    if reuse and stored.exists() and json.loads(stored.read_text()).get("key") == key:
        return json.loads(stored.read_text())
    work.mkdir(parents=True, exist_ok=True)
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    settled = run_settle(setup, work, work / "settle.log", ranks=ranks)
    t1 = time.perf_counter()
    print(f"{spec}: settled {settled['elements']} elements in {t1 - t0:.0f} s", flush=True)
    drawn = run_draw(setup, work, work, work / "draw.log", ranks=ranks)
    t2 = time.perf_counter()
    print(f"{spec}: drew {drawn['events']} events in {t2 - t1:.0f} s", flush=True)
    calibration = measure(setup, *read_frames(work, setup))
    zones = cfg["cave"]["zones"]
    log, _, _ = build_histories(
        setup,
        work,
        work / "histories.h5",
        ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"]),
        zones["strain_neighbours"],
        "bench",
        strain_interval_months=zones["strain_interval_months"],
    )
    write_draw_log(work / "draw_log.csv", log)
    t3 = time.perf_counter()
    grid = psd.grid_from_config(cfg["size_classes"])
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    sector = DrawnSector.from_files(
        work / "histories.h5", work / "draw_log.csv", grid, primary, cfg["mine"], cfg["cave"]
    )
    prediction = sector.predict(CaveMaterial.from_config(cfg))
    drawn_table = sector.drawn
    result = {
        "key": key,
        "case": spec,
        "radius_m": setup.element_radius_m,
        "rolling_friction": setup.rolling_friction,
        "friction": setup.friction,
        "opening_m": setup.geometry.opening_m,
        "elements": settled["elements"],
        "events": drawn["events"],
        "drawn_elements": len(log.table),
        "ranks": ranks,
        "load_before": load,
        "settle_s": t1 - t0,
        "draw_s": t2 - t1,
        "histories_s": t3 - t2,
        "b_m": calibration["b_m"],
        "b_block_se_m": calibration["b_block_se_m"],
        "h0_m": calibration["h0_m"],
        "heights_fitted": calibration["heights_fitted"],
        "slip_work_j_per_kg": float(drawn_table["slip_work_j"].sum() / drawn_table["mass_kg"].sum()),
        "budget_slip_j": drawn["energy_budget"]["slip_j"],
        "budget_gravity_work_j": drawn["energy_budget"]["gravity_work_j"],
        "drawn_kg": float(log.total_kg),
        "p50_m": [float(psd.size_at_passing(grid, r, 0.5)) for r in prediction.sector["drawpoint"]],
        "p80_m": [float(psd.size_at_passing(grid, r, 0.8)) for r in prediction.sector["drawpoint"]],
        "window_elements": [int(np.sum(drawn_table["window"] == k)) for k in range(len(REPORT_MONTHS))],
    }
    stored.write_text(json.dumps(result, indent=1))
    for folder in ("frames", "energy"):
        for path in (work / folder).glob("*"):
            path.unlink()
    return result


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--cases", nargs="+", default=list(CASES))
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--workdir", type=Path, default=Path("/tmp/cave_resolution"))
    parser.add_argument("--reuse", action="store_true")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "cave_resolution.csv")
    args = parser.parse_args()
    base = load_config(HERE.parent / "config" / "config.yaml")
    grid = psd.grid_from_config(base["size_classes"])
    d50 = psd.summary_statistics(grid, psd.primary_from_config(base["primary_psd"], grid))["p50_m"]
    rows = []
    for spec in args.cases:
        try:
            r = run_case(spec, args.workdir, args.ranks, args.reuse)
        except (SettleError, HangUpError) as exc:  # a contact law the column cannot settle or flow with
            print(f"{spec}: failed: {exc}", flush=True)
            continue
        row = {k: v for k, v in r.items() if k not in ("key", "p50_m", "p80_m", "window_elements")}
        for k in range(len(REPORT_MONTHS)):
            row[f"p50_m_w{k + 1}"] = r["p50_m"][k]
            row[f"p80_m_w{k + 1}"] = r["p80_m"][k]
            row[f"elements_w{k + 1}"] = r["window_elements"][k]
        for h in REPORT_HEIGHTS_M:
            row[f"imz_width_m_{h:g}"] = float(imz.kinematic_width_m(r["b_m"], r["h0_m"], h))
            row[f"rule_d50_m_{h:g}"] = float(imz.rule_width_m(h, d50))
        row["cost_s"] = r["settle_s"] + r["draw_s"] + r["histories_s"]
        rows.append(row)
        print(
            f"{spec}: B = {r['b_m']:.2f} ± {r['b_block_se_m']:.2f} m, H0 = {r['h0_m']:.1f} m, "
            f"IMZ at 12 m {row['imz_width_m_12']:.1f} m (rule {row['rule_d50_m_12']:.1f} m), "
            f"P50 {r['p50_m']}, slip {r['slip_work_j_per_kg']:.0f} J/kg, cost {row['cost_s']:.0f} s",
            flush=True,
        )
    table = pd.DataFrame(rows)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out, index=False, float_format="%.6g")
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5), constrained_layout=True)
    for _, row in table.iterrows():
        label = row["case"]
        left.plot(row["cost_s"], row["imz_width_m_12"], "o", ms=7, label=label)
        right.plot(row["cost_s"], row["p50_m_w2"], "o", ms=7, label=label)
    left.axhline(table["rule_d50_m_12"].iloc[0], color="C3", ls="--", label=f"rule, mine d50 {d50:.2f} m")
    left.axhline(SIDE_M, color="grey", ls=":", label=f"sector side {SIDE_M:g} m (walls)")
    cost = "settle + draw + histories wall time (s)"
    left.set(xscale="log", xlabel=cost, ylabel="IMZ width 12 m above the apex (m)", ylim=(0.0, None),
             title="IMZ width against cost")  # fmt: skip
    right.set(xscale="log", xlabel=cost,
              ylabel=f"drawpoint P50, months {REPORT_MONTHS[0]:g}–{REPORT_MONTHS[1]:g} (m)",
              title="Drawpoint P50 against cost")  # fmt: skip
    for ax in (left, right):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(args.out.with_suffix(".png"), dpi=150)
    print(f"wrote {args.out} and {args.out.with_suffix('.png')}")


if __name__ == "__main__":
    main()
