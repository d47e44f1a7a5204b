"""Does Hardin's compression converge with sampling? And what does the fractal dimension D do?

    .venv/bin/snakemake --cores 2 --forcerun cave_draw --notemp      # keep the draw's frames
    .venv/bin/python benchmarks/bench_hardin_sampling.py [--config config/config.yaml]

``sampling``: the element histories of one finished draw are rebuilt from every frame and from every
4th frame (what ``cave.draw.sample_every_events: 4`` samples: the DEM's trajectory does not depend on
its dumps), and the drawpoint PSD is predicted with Hardin at each element's largest interval
time-mean stress (the default) and at its largest sampled stress (the measure before). Per window:
drawpoint P50 and % < 1 mm for both samplings and their differences. The frames must still be on
disk (``--notemp``). Writes benchmarks/results/hardin_sampling.md.

``fractal``: the drawpoint PSD at the mine's D and at the paper's D = 2.5 (eq. of the limiting
grading F = (d/d_max)^(3−D)), from the every-frame histories. Writes
docs/figures/hardin_fractal_dimension.png and benchmarks/results/hardin_fractal_dimension.md.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from cavefrag.cave.draw_log import write_draw_log
from cavefrag.cave.elements import build_histories
from cavefrag.cave.keys import CaveDemKeys
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.work_table import WORK_TABLE
from cavefrag.cave.zones import ZoneThresholds
from cavefrag.comminution import psd
from cavefrag.config import load_config
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results"


def draw_dir(cfg: dict) -> Path:
    keys = CaveDemKeys.from_config(cfg)
    return REPO / "results" / "cave" / f"settle_{keys.settle_hash}" / f"draw_{keys.draw_hash}"


def histories_from(cfg: dict, workdir: Path, every: int, out: Path) -> tuple[Path, Path]:
    """Histories and draw log from every ``every``-th frame of ``workdir`` (symlinked into ``out``)."""
    keys = CaveDemKeys.from_config(cfg)
    setup = CaveSetup.from_config(keys.settle, keys.draw)
    frames = sorted((workdir / "frames").glob("frame_*.bin"), key=lambda p: int(p.stem[6:]))
    if len(frames) < 2:
        raise SystemExit(f"{workdir}/frames holds {len(frames)} frames: run the draw with --notemp first")
    site = out / f"every_{every}"
    (site / "frames").mkdir(parents=True)
    (site / WORK_TABLE).parent.mkdir(parents=True)
    for frame in frames[::every]:
        (site / "frames" / frame.name).symlink_to(frame)
    (site / "drawn").symlink_to(workdir / "drawn")
    (site / WORK_TABLE).symlink_to(workdir / WORK_TABLE)
    zones = cfg["cave"]["zones"]
    thresholds = ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"])
    log, _, _ = build_histories(setup, site, site / "histories.h5", thresholds, zones["strain_neighbours"],
                                "bench", strain_interval_months=zones["strain_interval_months"])  # fmt: skip
    write_draw_log(site / "draw_log.csv", log)
    return site / "histories.h5", site / "draw_log.csv"


def predict(cfg: dict, histories: Path, log: Path, measure: str) -> tuple[psd.SizeGrid, dict, list[str]]:
    grid = psd.grid_from_config(cfg["size_classes"])
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    sector = DrawnSector.from_files(histories, log, grid, primary, cfg["mine"], cfg["cave"])
    if measure == "sampled maximum":
        drawn = sector.drawn.assign(max_interval_mean_stress_pa=sector.drawn["max_mean_stress_pa"])
        sector = dataclasses.replace(sector, drawn=drawn)
    result = sector.predict(CaveMaterial.from_config(cfg))
    return grid, result.sector, [w.label for w in sector.windows]


def stats(grid: psd.SizeGrid, retained: np.ndarray) -> tuple[float, float]:
    return psd.size_at_passing(grid, retained, 0.5), 100.0 * float(psd.passing_at(grid, retained, [1e-3])[0])


def sampling(cfg: dict, work: Path) -> None:
    workdir = draw_dir(cfg)
    files = {k: histories_from(cfg, workdir, k, work) for k in (1, 4)}
    lines = ["| window | Hardin stress | P50, every event | P50, every 4th | Δ P50 | < 1 mm, every event | "
             "< 1 mm, every 4th | Δ (pp) |", "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for measure in ("interval time-mean (default)", "sampled maximum"):
        runs = {k: predict(cfg, *files[k], measure) for k in (1, 4)}
        grid, _, labels = runs[1]
        for w, label in enumerate(labels):
            (p1, f1), (p4, f4) = (stats(grid, runs[k][1]["drawpoint"][w]) for k in (1, 4))
            lines.append(f"| {label} | {measure} | {p1:.3f} m | {p4:.3f} m | {100 * (p4 / p1 - 1):+.1f} % | "
                         f"{f1:.2f} % | {f4:.2f} % | {f4 - f1:+.2f} |")  # fmt: skip
    title = "# Hardin compression against sampling (default mine)"
    how = "`benchmarks/bench_hardin_sampling.py`: one draw, histories from every frame and every 4th."
    text = "\n".join([title, "", how, "", *lines, ""])
    (RESULTS / "hardin_sampling.md").write_text(text)
    print(text)


def fractal(cfg: dict, work: Path) -> None:
    histories, log = histories_from(cfg, draw_dir(cfg), 1, work / "fractal")
    paper = copy.deepcopy(cfg)
    paper["ore"]["hardin"]["fractal_dimension"] = 2.5
    fig, ax = plt.subplots(figsize=(7.5, 5))
    rows = ["| D | window | drawpoint P50 | P80 | < 1 mm |", "|---|---|---|---|---|"]
    for config, style in ((cfg, "-"), (paper, "--")):
        grid, sector, labels = predict(config, histories, log, "interval time-mean (default)")
        d = config["ore"]["hardin"]["fractal_dimension"]
        for w, label in enumerate(labels):
            retained = sector["drawpoint"][w]
            curve = 100 * psd.passing(retained)
            ax.semilogx(grid.upper_m * 1e3, curve, style, label=f"D = {d:g}, {label}")
            p50, fines = stats(grid, retained)
            p80 = psd.size_at_passing(grid, retained, 0.8)
            rows.append(f"| {d:g} | {label} | {p50:.3f} m | {p80:.3f} m | "
                        f"{fines:.2f} % |")  # fmt: skip
        if config is cfg:
            before = 100 * psd.passing(sector["cave_shear"][0])
            ax.semilogx(
                grid.upper_m * 1e3, before, ":", color="grey", label=f"before compression, {labels[0]}"
            )
    ax.set_xlabel("size (mm)")
    ax.set_ylabel("cumulative passing (%)")
    ax.set_title("Drawpoint PSD: Hardin's limiting grading at D = 2.8 (default) and 2.5 (paper)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = REPO / "docs" / "figures" / "hardin_fractal_dimension.png"
    fig.savefig(out, dpi=120)
    text = "\n".join(["# Hardin's fractal dimension D (default mine)", "", *rows, ""])
    (RESULTS / "hardin_fractal_dimension.md").write_text(text)
    print(text, f"\nchart: {out}")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("what", nargs="*", help="sampling and/or fractal (default: both)")
    parser.add_argument("--config", default=str(REPO / "config" / "config.yaml"))
    args = parser.parse_args()
    unknown = set(args.what) - {"sampling", "fractal"}
    if unknown:
        parser.error(f"unknown {sorted(unknown)}: choose sampling and/or fractal")
    cfg = load_config(args.config)
    with tempfile.TemporaryDirectory() as tmp:
        for what in args.what or ["sampling", "fractal"]:
            {"sampling": sampling, "fractal": fractal}[what](cfg, Path(tmp) / what)


if __name__ == "__main__":
    main()
