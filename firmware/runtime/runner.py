"""A real-time loop at a fixed rate: absolute deadlines (no drift), jitter and overrun counts.

Tick k is due at start + k * period. The loop sleeps until the deadline (a coarse sleep,
then a short spin for the last `spin_s`), calls the step, and measures how late it woke.
A step that runs past the next deadline is an overrun; deadlines already missed are skipped,
never bunched up, so the robot does not replay a burst of late ticks.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

DEFAULT_SPIN_S = 0.0003
WINDOW_TICKS = 90_000  # percentiles over the last 30 min at 50 Hz (bounded memory)


@dataclass(frozen=True)
class JitterStats:
    """Wake-up lateness (s) of the ticks, and how many were overrun or skipped."""

    ticks: int
    p50_s: float
    p99_s: float
    max_s: float
    overruns: int
    skipped: int

    def to_json(self) -> dict[str, float | int]:
        """For the structured log: milliseconds."""
        return {
            "ticks": self.ticks,
            "jitter_p50_ms": round(self.p50_s * 1e3, 4),
            "jitter_p99_ms": round(self.p99_s * 1e3, 4),
            "jitter_max_ms": round(self.max_s * 1e3, 4),
            "overruns": self.overruns,
            "skipped": self.skipped,
        }


class RealTimeRunner:
    """Calls `step(t, late)` every `period_s` (t = seconds since start on the deadline grid)."""

    def __init__(
        self,
        period_s: float,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        spin_s: float = DEFAULT_SPIN_S,
    ) -> None:
        if not period_s > 0.0:
            raise ValueError(f"RealTimeRunner: period_s must be > 0, got {period_s}")
        self.period_s = period_s
        self._clock = clock
        self._sleep = sleep
        self._spin_s = spin_s
        self._lateness: deque[float] = deque(maxlen=WINDOW_TICKS)
        self._ticks = 0
        self._max_late = 0.0
        self.overruns = 0
        self.skipped = 0
        self.stop_event = threading.Event()

    def run(
        self, step: Callable[[float, float], None], duration_s: float | None = None
    ) -> JitterStats:
        """Tick until `duration_s` has passed or `stop_event` is set; the jitter figures."""
        start = self._clock()
        k = 0
        while not self.stop_event.is_set():
            deadline = start + k * self.period_s
            if duration_s is not None and k * self.period_s > duration_s + 1e-9:
                break
            remaining = deadline - self._clock()
            if remaining > self._spin_s:
                self._sleep(remaining - self._spin_s)
            while self._clock() < deadline:
                pass
            woke = self._clock()
            late = woke - deadline
            self._lateness.append(late)
            self._ticks += 1
            self._max_late = max(self._max_late, late)
            step(k * self.period_s, late)
            done = self._clock()
            next_k = k + 1
            if done > start + next_k * self.period_s:
                self.overruns += 1
                missed = int((done - start) / self.period_s) + 1
                self.skipped += missed - next_k
                next_k = missed
            k = next_k
        return self.stats()

    def stats(self) -> JitterStats:
        """Jitter so far (percentiles over the last WINDOW_TICKS ticks, max over all)."""
        if not self._lateness:
            return JitterStats(0, 0.0, 0.0, 0.0, self.overruns, self.skipped)
        lateness = np.asarray(self._lateness)
        return JitterStats(
            self._ticks,
            float(np.percentile(lateness, 50)),
            float(np.percentile(lateness, 99)),
            self._max_late,
            self.overruns,
            self.skipped,
        )
