"""A robot's trail and the fitness of its evaluation window: pure logic, no I/O.

Noise: fixes are smoothed by a component-wise median over the last `smoothing_s` seconds
(robust to a single wild fix), and the path only grows when the smoothed position has moved
more than `deadband_m` from the last accepted point. With camera noise of sigma = 3 mm per axis
at 30 Hz, the median of ~9 fixes has sigma ~ 1.3 mm, so the distance between two smoothed
positions of a robot standing still exceeds the 10 mm default with probability ~ exp(-16) per
fix: a still robot accumulates no path. The price is that the last open segment (< deadband)
of a moving robot is not counted yet. Raise the deadband for noisier or slower cameras
(about 6 x sigma_raw / sqrt(fixes per smoothing window)).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

from arena.vision.pose_filter import Fix
from firmware.navigation.pose import Pose
from firmware.tracking import MAX_PLAUSIBLE_SPEED_M_S, walked_path  # the robots' rules, shared

DIRECTED_EPSILON = 1e-9  # the "infinitesimal constant" of eq. 6.5
DIRECTED_PENALTY_FACTOR = 0.01  # fp of eq. 6.3, as in the thesis experiments
ONLINE_DISPLACEMENT_WEIGHT = 5.0  # f = v + 5 s (eq. 3.1 / 5.1)


@dataclass(frozen=True)
class TrailParams:
    """How fixes become a trail: smoothing window, path deadband, online window."""

    smoothing_s: float = 0.3
    deadband_m: float = 0.01
    online_window_s: float = 12.0
    max_trail_points: int = 5000

    def __post_init__(self) -> None:
        for name in ("smoothing_s", "deadband_m", "online_window_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")
        if self.online_window_s <= 0.0:
            raise ValueError("online_window_s: must be > 0")
        if self.max_trail_points < 2:
            raise ValueError("max_trail_points: must be >= 2")


@dataclass(frozen=True)
class Sample:
    """A smoothed position of a robot at time t with the trail's total path length so far."""

    t: float
    x: float
    y: float
    heading: float
    path: float


@dataclass(frozen=True)
class Window:
    """An evaluation window: where and when it started, and the total path length then."""

    t: float
    x: float | None = None
    y: float | None = None
    heading: float | None = None
    path: float = 0.0


@dataclass(frozen=True)
class DirectedFitness:
    """Eq. 6.1-6.5 for one target direction (radians, CCW from the floor's +x)."""

    target: float
    delta: float
    projection: float
    penalty: float
    fitness: float


@dataclass(frozen=True)
class OnlineFitness:
    """Eq. 3.1 / 5.1 over the sliding window: f = v + 5 s."""

    fitness: float
    path: float
    displacement: float
    window: float


@dataclass(frozen=True)
class FitnessReport:
    """Fitness of the evaluation window since the last start, at time `now` (SI units)."""

    start: float
    duration: float
    displacement: float
    path: float
    speed: float
    online: OnlineFitness
    valid: bool = True
    reason: str | None = None  # why the window cannot be scored


@dataclass(frozen=True)
class TrailState:
    """What a trail needs to resume after a restart."""

    path: float
    anchor: tuple[float, float] | None
    window: Window
    last: Sample | None
    points: tuple[tuple[float, float, float], ...]
    history: tuple[Sample, ...]


def angle_between(a: float, b: float) -> float:
    """The smallest angle between two directions (eq. 6.1), in [0, pi]."""
    d = abs(math.remainder(a - b, math.tau))
    return min(d, math.tau - d)


def directed_fitness(
    start: tuple[float, float],
    end: tuple[float, float],
    path: float,
    target: float,
    penalty_factor: float = DIRECTED_PENALTY_FACTOR,
) -> DirectedFitness:
    """Directed locomotion fitness (eq. 6.5) from start c0 to end c1 along target direction.

    lengthTra is the walked path (firmware.tracking.walked_path): never shorter than the
    straight distance.
    """
    dx, dy = end[0] - start[0], end[1] - start[1]
    distance = math.hypot(dx, dy)
    delta = 0.0 if distance == 0.0 else angle_between(math.atan2(dy, dx), target)
    along = dx * math.cos(target) + dy * math.sin(target)
    sign = 1.0 if delta < math.pi / 2 else -1.0
    projection = sign * abs(along)
    penalty = penalty_factor * abs(-dx * math.sin(target) + dy * math.cos(target))
    length = walked_path(path, distance)
    fitness = abs(projection) / (length + DIRECTED_EPSILON) * (projection / (delta + 1.0) - penalty)
    return DirectedFitness(target, delta, projection, penalty, fitness)


def _circular_mean(angles: Iterable[float]) -> float:
    values = list(angles)
    return math.atan2(sum(map(math.sin, values)), sum(map(math.cos, values)))


def _median(values: list[float]) -> float:
    """The median of a non-empty list, as `statistics.median` gives it (sorts the list)."""
    values.sort()
    n = len(values)
    half = n // 2
    if n % 2:
        return values[half]
    return (values[half - 1] + values[half]) / 2


class Trail:
    """One robot's smoothed positions, accumulated path and evaluation window."""

    def __init__(self, params: TrailParams, start_t: float = 0.0) -> None:
        """A trail with no fixes yet whose window starts at start_t."""
        self.params = params
        self._recent: deque[Fix] = deque()
        self._history: deque[Sample] = deque()
        self._path = 0.0
        self._anchor: tuple[float, float] | None = None
        self._window = Window(start_t)
        self._last: Sample | None = None
        self._points: deque[tuple[float, float, float]] = deque(maxlen=params.max_trail_points)

    @property
    def last(self) -> Sample | None:
        """The latest smoothed sample, or None before the first fix."""
        return self._last

    @property
    def window(self) -> Window:
        """The current evaluation window."""
        return self._window

    def points(self) -> list[tuple[float, float, float]]:
        """The accepted trail points (t, x, y) of the current window, oldest first."""
        return list(self._points)

    def add(self, fix: Fix) -> Sample | None:
        """Take one fix; returns the new smoothed sample, or None if the fix is out of order."""
        if self._last is not None and fix.t <= self._last.t:
            return None
        recent = self._recent
        recent.append(fix)
        oldest = fix.t - self.params.smoothing_s
        while recent and recent[0].t < oldest:
            recent.popleft()
        x = _median([f.x for f in recent])
        y = _median([f.y for f in recent])
        heading = _circular_mean([f.heading for f in recent])
        if self._anchor is None:
            self._anchor = (x, y)
            self._points.append((fix.t, x, y))
        else:
            step = math.hypot(x - self._anchor[0], y - self._anchor[1])
            if step > self.params.deadband_m:
                self._path += step
                self._anchor = (x, y)
                self._points.append((fix.t, x, y))
        sample = Sample(fix.t, x, y, heading, self._path)
        self._last = sample
        if self._window.x is None:
            self._window = Window(self._window.t, x, y, heading, self._path)
        self._history.append(sample)
        horizon = fix.t - self.params.online_window_s
        while len(self._history) > 1 and self._history[1].t <= horizon:
            self._history.popleft()
        return sample

    def start(self, t: float) -> Window:
        """Restart the evaluation window at time t from the current smoothed position."""
        last = self._last
        self._points.clear()
        if last is None:
            self._window = Window(t, path=self._path)
        else:
            self._anchor = (last.x, last.y)
            self._points.append((t, last.x, last.y))
            self._window = Window(t, last.x, last.y, last.heading, self._path)
        return self._window

    def _history_at(self, t: float) -> Sample | None:
        """The smoothed position at time t, interpolated between samples; None if none yet."""
        history = self._history
        if not history:
            return None
        if t <= history[0].t:
            return history[0]
        prev = history[0]
        for sample in history:
            if sample.t >= t:
                u = (t - prev.t) / (sample.t - prev.t)
                return Sample(
                    t,
                    prev.x + u * (sample.x - prev.x),
                    prev.y + u * (sample.y - prev.y),
                    prev.heading,
                    prev.path + u * (sample.path - prev.path),
                )
            prev = sample
        return history[-1]

    def online(self, now: float) -> OnlineFitness:
        """Eq. 3.1 / 5.1 over the last online_window_s seconds before now."""
        last = self._last
        begin = self._history_at(now - self.params.online_window_s)
        if last is None or begin is None or last.t <= now - self.params.online_window_s:
            return OnlineFitness(0.0, 0.0, 0.0, 0.0)
        path = last.path - begin.path
        displacement = math.hypot(last.x - begin.x, last.y - begin.y)
        return OnlineFitness(
            path + ONLINE_DISPLACEMENT_WEIGHT * displacement,
            path,
            displacement,
            last.t - begin.t,
        )

    def report(self, now: float) -> FitnessReport:
        """Displacement, path, duration and speed of the window, and the online fitness."""
        window, last = self._window, self._last
        duration = max(0.0, now - window.t)
        displacement = 0.0
        path = 0.0
        if last is not None and window.x is not None and window.y is not None:
            displacement = math.hypot(last.x - window.x, last.y - window.y)
            path = last.path - window.path
        speed = displacement / duration if duration > 0.0 else 0.0
        reason = None
        if last is None or last.t < window.t:
            reason = "no fix of the robot since the window started"
        elif speed > MAX_PLAUSIBLE_SPEED_M_S:
            reason = (
                f"{speed:.2f} m/s over {duration:.3f} s is not a walking robot "
                f"(> {MAX_PLAUSIBLE_SPEED_M_S:g} m/s): a tracking jump"
            )
        return FitnessReport(
            window.t,
            duration,
            displacement,
            path,
            speed,
            self.online(now),
            reason is None,
            reason,
        )

    def poses(self) -> tuple[Pose | None, Pose | None]:
        """The window's start pose and the latest smoothed pose (None before they are known)."""
        window, last = self._window, self._last
        start = (
            None
            if window.x is None or window.y is None or window.heading is None
            else Pose(window.x, window.y, window.heading)
        )
        end = None if last is None or last.t < window.t else Pose(last.x, last.y, last.heading)
        return start, end

    def directed(self, target: float) -> DirectedFitness | None:
        """Eq. 6.5 for the window so far, or None before the robot has been seen in it."""
        window, last = self._window, self._last
        if last is None or window.x is None or window.y is None:
            return None
        return directed_fitness(
            (window.x, window.y), (last.x, last.y), last.path - window.path, target
        )

    def state(self) -> TrailState:
        """A snapshot from which `restore` resumes this trail."""
        return TrailState(
            self._path,
            self._anchor,
            self._window,
            self._last,
            tuple(self._points),
            tuple(self._history),
        )

    @classmethod
    def restore(cls, params: TrailParams, state: TrailState) -> Trail:
        """A trail that continues from a snapshot (e.g. read back from the store)."""
        trail = cls(params, state.window.t)
        trail._path = state.path
        trail._anchor = state.anchor
        trail._window = state.window
        trail._last = state.last
        trail._points.extend(state.points)
        trail._history.extend(state.history)
        if state.last is not None:
            last = state.last
            trail._recent.append(Fix(-1, last.x, last.y, last.heading, last.t))
        return trail
