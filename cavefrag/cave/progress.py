"""Progress of a cave draw, from the deck's line ``CAVEFRAG progress <event> <month> <drawn> <elements>``
after every event: a line at least every simulated month (every tenth of a shorter draw) with the
months and elements drawn, atom-steps per second and an ETA (:class:`cavefrag.core.progress.Progress`)."""

from __future__ import annotations

import re
import time
from collections.abc import Callable

from cavefrag.core.progress import Progress

_LINE = re.compile(r"^CAVEFRAG progress (\d+) (\S+) (\d+) (\d+)\s*$")


def is_progress_line(text: str) -> bool:
    """Whether ``text`` is the deck's line after an event."""
    return _LINE.match(text) is not None


class DrawProgress:
    """Feed it LIGGGHTS's screen lines (``on_line`` of :func:`cavefrag.liggghts.runner.run_liggghts`)."""

    def __init__(
        self, draw_months: float, event_steps: int, clock: Callable[[], float] = time.perf_counter
    ) -> None:
        self.progress = Progress("cave draw", draw_months, "months", min(1.0, draw_months / 10.0), clock)
        self.event_steps = event_steps
        self.atom_steps = 0

    def line(self, text: str) -> str | None:
        """The progress line logged for ``text``, if any."""
        match = _LINE.match(text)
        if not match:
            return None
        event, month, drawn, elements = match.groups()
        self.atom_steps += self.event_steps * int(elements)  # elements after the event: a close estimate
        elapsed = self.progress.clock() - self.progress.start
        rate = f"{self.atom_steps / elapsed:.2g} atom-steps/s" if elapsed > 0 else "? atom-steps/s"
        return self.progress.update(float(month), f"{int(drawn)} elements drawn (event {event}), {rate}")
