"""Progress lines of long runs: done of total, rate and an estimated time to finish.

Lines go to the ``cavefrag.core.progress`` logger, which :func:`cavefrag.core.logsetup.log_to` also sends to
standard error, so that they show in the normal ``snakemake`` / ``make run`` output as well as in
the rule's log.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

LOG = logging.getLogger("cavefrag.core.progress")  # cavefrag.core.logsetup.PROGRESS_LOGGER


def format_duration(seconds: float) -> str:
    """``1 h 02 min``, ``3 min 05 s`` or ``12 s`` (``?`` when unknown)."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    seconds = round(seconds)
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    if hours:
        return f"{hours} h {minutes:02d} min"
    return f"{minutes} min {secs:02d} s" if minutes else f"{secs} s"


class Progress:
    """Reports ``update(done)`` each time ``done`` passes the next multiple of ``step`` (and at the
    end): ``<what>: <done> of <total> <unit> (<%>), <extra>, elapsed …, ETA …``.

    ``clock`` is injectable for tests; the ETA assumes the remaining work goes at the mean rate so far.
    """

    def __init__(
        self,
        what: str,
        total: float,
        unit: str,
        step: float,
        clock: Callable[[], float] = time.perf_counter,
        logger: logging.Logger = LOG,
    ) -> None:
        if not (total > 0 and step > 0):
            raise ValueError(f"progress of {what}: total {total!r} and step {step!r} must be positive")
        self.what, self.total, self.unit, self.step = what, float(total), unit, float(step)
        self.clock, self.logger = clock, logger
        self.start = clock()
        self.next_report = self.step
        self.lines: list[str] = []

    def update(self, done: float, extra: str = "") -> str | None:
        """Log a line if ``done`` reached the next report point (or the total); return it."""
        if done < min(self.next_report, self.total) - 1e-12 * self.total:
            return None
        while self.next_report <= done + 1e-12 * self.total:
            self.next_report += self.step
        elapsed = self.clock() - self.start
        fraction = min(done / self.total, 1.0)
        eta = elapsed * (1.0 - fraction) / fraction if fraction > 0 else math.inf
        amounts = f"{_amount(done)} of {_amount(max(self.total, done))} {self.unit}"  # a run may overshoot
        parts = [f"{self.what}: {amounts} ({100.0 * fraction:.0f} %)"]
        parts += [extra] if extra else []
        parts += [f"elapsed {format_duration(elapsed)}", f"ETA {format_duration(eta)}"]
        line = ", ".join(parts)
        self.logger.info("%s", line)
        self.lines.append(line)
        return line


def _amount(value: float) -> str:
    """Whole numbers as integers (``23 300``), others to 3 significant digits."""
    if float(value).is_integer() and abs(value) >= 100:
        return f"{int(value):,}".replace(",", " ")
    return f"{value:.3g}"


class ThermoProgress:
    """Progress of a LIGGGHTS run of ``total_steps`` from its thermo rows (``Step …`` header, then
    rows of numbers whose first column is the step), fed its screen lines one at a time
    (``on_line`` of :func:`cavefrag.liggghts.runner.run_liggghts`); a line every tenth of the run,
    counted from the first step seen."""

    def __init__(self, what: str, total_steps: int, clock: Callable[[], float] = time.perf_counter) -> None:
        self.progress = Progress(what, total_steps, "steps", total_steps / 10.0, clock)
        self.first_step: int | None = None
        self.in_table = False

    def line(self, text: str) -> str | None:
        """The progress line logged for ``text``, if any."""
        words = text.split()
        if words[:1] == ["Step"]:
            self.in_table = True
            return None
        if not self.in_table or not words or not all(_is_number(w) for w in words):
            self.in_table = self.in_table and bool(words) and not text.startswith("Loop time")
            return None
        step = int(float(words[0]))
        self.first_step = step if self.first_step is None else self.first_step
        return self.progress.update(step - self.first_step)


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True
