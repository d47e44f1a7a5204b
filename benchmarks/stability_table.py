"""Stability where the methods fail (issue 8 item 3, docs/design.md §10): every failure mode run directly.

    .venv/bin/python benchmarks/stability_table.py

Nine cases, each driven to where its method fails, on small inputs and tiny real LIGGGHTS decks (the CI
shear cell; the CI cave sector cut to one drawpoint and 40 m of column): a few seconds in all. For
each run the table gives what is expected (refused with a one-line error, flagged, or finite and
mass-conserving), what was observed in this run, and the pytest node id that pins the behaviour.
Writes benchmarks/results/stability.csv and benchmarks/results/stability.md; exits 1 if an observed
outcome does not match its expectation.

The rows are built in ``stability_rows_dem.py`` (1, 8: LIGGGHTS), ``stability_rows_fits.py`` (2, 7, 9) and
``stability_rows_comminution.py`` (3–6), on the helpers of ``stability_common.py``. Each row's node id
comes from the table of the tests that pin the cases, ``tests/stability_cases.py``, which the
tests take their parametrize ids from (``tests/test_stability_cases.py`` checks it against pytest's
collection).
"""

from __future__ import annotations

import dataclasses
import re
import sys
import tempfile
from pathlib import Path

import pandas as pd
from stability_common import HERE, ore
from stability_rows_comminution import breakage_rows, crusher_rows, empty_class_rows, hardin_rows
from stability_rows_dem import hang_up_rows, timestep_rows
from stability_rows_fits import attrition_rows, backanalysis_rows, memory_rows


def markdown(table: pd.DataFrame) -> str:
    def cell(text: str) -> str:
        text = str(text).replace("|", "\\|")
        return text if len(text) <= 220 else text[:217] + "…"

    lines = [
        "# Stability where the methods fail (benchmarks/stability_table.py)",
        "",
        "Each failure mode of issue 8 item 3, run directly on small inputs and tiny real LIGGGHTS decks. "
        "*Observed* is this run's outcome (errors shortened to 220 characters; full text in stability.csv); "
        "*test* is the pytest node that fails if the behaviour regresses.",
        "",
        "| case | method | input | expected | observed | test |",
        "|---|---|---|---|---|---|",
    ]
    for row in table.itertuples(index=False):
        test = f"`{row.test}`"
        lines.append(
            "| "
            + " | ".join(
                [
                    cell(row.case),
                    cell(row.method),
                    cell(row.input),
                    cell(row.expected),
                    cell(row.observed),
                    test,
                ]
            )
            + " |"
        )
    return "\n".join(lines) + "\n"


def main() -> int:
    rock = ore()
    with tempfile.TemporaryDirectory(prefix="cavefrag_stability_") as tmp:
        work = Path(tmp)
        rows = [
            *timestep_rows(work),
            *attrition_rows(),
            *breakage_rows(rock),
            *hardin_rows(),
            *crusher_rows(rock),
            *empty_class_rows(rock),
            *backanalysis_rows(),
            *hang_up_rows(work),
            *memory_rows(),
        ]
    failed = [row for row in rows if not re.search(row.pattern, row.observed)]
    table = pd.DataFrame([{k: v for k, v in dataclasses.asdict(r).items() if k != "pattern"} for r in rows])
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    table.to_csv(out / "stability.csv", index=False)
    (out / "stability.md").write_text(markdown(table))
    for row in rows:
        print(f"[{'ok ' if row not in failed else 'BAD'}] {row.case} | {row.input} | {row.observed[:150]}")
    print(
        f"wrote {out / 'stability.csv'} and {out / 'stability.md'}; {len(failed)} of {len(rows)} unexpected"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
