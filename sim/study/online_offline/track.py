"""A robot's recent floor positions and the online locomotion fitness f = v + 5 s (eq. 3.1).

Positions are sampled every `every_ticks` control ticks (10 Hz at 50 Hz control); v is the
length of the sampled path over the window and s the straight line from its first to its
last point. Sampling sets how much wobble counts as path: the thesis's Revolve read poses
at a few hertz, so 10 Hz keeps the gait and drops most of the physics jitter.
"""

from __future__ import annotations

import itertools
import math
from collections import deque

DISPLACEMENT_WEIGHT = 5.0
SAMPLE_EVERY_TICKS = 5


class Track:
    """A sliding window of (t, x, y) samples."""

    def __init__(self, window_s: float) -> None:
        self.window_s = window_s
        self._points: deque[tuple[float, float, float]] = deque()

    def add(self, t: float, x: float, y: float) -> None:
        """A new sample; samples older than the window (from the newest) are dropped."""
        self._points.append((t, x, y))
        while self._points and t - self._points[0][0] > self.window_s + 1e-9:
            self._points.popleft()

    def clear(self) -> None:
        """Forget every sample."""
        self._points.clear()

    @property
    def span_s(self) -> float:
        """Time between the oldest and the newest sample."""
        if len(self._points) < 2:
            return 0.0
        return self._points[-1][0] - self._points[0][0]

    def path_m(self) -> float:
        """Length of the sampled path in the window."""
        points = list(self._points)
        return sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in itertools.pairwise(points))

    def displacement_m(self) -> float:
        """Straight line from the oldest to the newest sample."""
        if len(self._points) < 2:
            return 0.0
        first, last = self._points[0], self._points[-1]
        return math.hypot(last[1] - first[1], last[2] - first[2])

    def fitness(self) -> float:
        """f = v + 5 s over the window."""
        return self.path_m() + DISPLACEMENT_WEIGHT * self.displacement_m()
