"""Per-marker smoothing of floor poses, with outlier rejection and fix ages.

Each marker has a constant-velocity Kalman filter per axis (x, y and the unwrapped
heading). A measurement that implies a jump faster than the speed gate is held back;
it replaces the track only when the following frames confirm it (the robot really was
moved, e.g. picked up). Headings are unwrapped against the filtered heading, so a
marker turning through +-pi never flips. A fix's age is the time since its marker was
last accepted (occlusion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Fix:
    """Where a marker was seen: floor metres, heading counter-clockwise from +x (rad), time (s).

    What tracking produces (this filter, or a tracker pushing fixes over HTTP) and the
    server's tracker stores.
    """

    marker: int
    x: float
    y: float
    heading: float
    t: float


@dataclass(frozen=True)
class FilterSettings:
    """Noise model and gates (SI units)."""

    position_noise: float = 0.001  # m, one measurement's standard deviation
    heading_noise: float = 0.005  # rad
    acceleration: float = 0.2  # m/s^2, white-noise acceleration of the motion model
    angular_acceleration: float = 5.0  # rad/s^2
    max_speed: float = 1.0  # m/s: faster jumps are outliers until confirmed
    max_turn_rate: float = 2 * math.pi  # rad/s
    gate_slack: float = 0.02  # m allowed beyond max_speed * dt (measurement noise)
    heading_slack: float = 0.3  # rad allowed beyond max_turn_rate * dt
    confirm: int = 3  # consecutive consistent outliers that move the track
    lost_after: float = 2.0  # s without a fix before a new sighting restarts the track

    def __post_init__(self) -> None:
        for name in (
            "position_noise",
            "heading_noise",
            "acceleration",
            "angular_acceleration",
            "max_speed",
            "max_turn_rate",
            "lost_after",
        ):
            if getattr(self, name) <= 0:
                raise ValueError(f"filter setting {name} must be positive")
        if self.confirm < 1:
            raise ValueError("filter setting confirm must be at least 1")


@dataclass(frozen=True)
class AxisState:
    """One axis of the constant-velocity filter: value, rate and their covariance."""

    value: float
    rate: float
    p00: float
    p01: float
    p11: float

    @staticmethod
    def start(value: float, noise: float) -> AxisState:
        """A fresh axis at a measurement, rate unknown."""
        return AxisState(value, 0.0, noise**2, 0.0, 1.0)

    def step(self, measured: float, dt: float, accel: float, noise: float) -> AxisState:
        """Predict over dt, then correct with a measurement."""
        q = accel**2
        v = self.value + self.rate * dt
        p00 = self.p00 + dt * (2 * self.p01 + dt * self.p11) + q * dt**4 / 4
        p01 = self.p01 + dt * self.p11 + q * dt**3 / 2
        p11 = self.p11 + q * dt**2
        s = p00 + noise**2
        k0, k1 = p00 / s, p01 / s
        residual = measured - v
        return AxisState(
            v + k0 * residual,
            self.rate + k1 * residual,
            (1 - k0) * p00,
            (1 - k0) * p01,
            p11 - k1 * p01,
        )


@dataclass(frozen=True)
class Track:
    """A marker's filter state, last accepted time and pending (unconfirmed) jumps."""

    x: AxisState
    y: AxisState
    heading: AxisState
    t: float
    pending: tuple[tuple[float, float, float, float], ...] = ()

    def fix(self, marker: int) -> Fix:
        """The filtered pose as a Fix (heading wrapped to (-pi, pi])."""
        return Fix(marker, self.x.value, self.y.value, wrap(self.heading.value), self.t)


def wrap(angle: float) -> float:
    """An angle in (-pi, pi]."""
    wrapped = math.remainder(angle, 2 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def nearest_turn(angle: float, reference: float) -> float:
    """`angle` plus the whole turns that bring it closest to `reference` (unwrapping)."""
    return reference + math.remainder(angle - reference, 2 * math.pi)


class PoseFilter:
    """Smooths marker measurements into fixes; one instance per camera."""

    def __init__(self, settings: FilterSettings | None = None) -> None:
        self.settings = settings or FilterSettings()
        self._tracks: dict[int, Track] = {}

    def update(self, marker: int, x: float, y: float, heading: float, t: float) -> Fix | None:
        """Feed one measurement; the new fix, or None when it was held back as an outlier."""
        s = self.settings
        track = self._tracks.get(marker)
        if track is None or t - track.t > s.lost_after:
            return self._restart(marker, x, y, heading, t)
        dt = t - track.t
        if dt <= 0:
            return track.fix(marker)
        unwrapped = nearest_turn(heading, track.heading.value)
        jump = math.hypot(x - track.x.value, y - track.y.value)
        turn = abs(unwrapped - track.heading.value)
        if jump > s.max_speed * dt + s.gate_slack or turn > s.max_turn_rate * dt + s.heading_slack:
            return self._hold(marker, track, (x, y, heading, t))
        moved = Track(
            track.x.step(x, dt, s.acceleration, s.position_noise),
            track.y.step(y, dt, s.acceleration, s.position_noise),
            track.heading.step(unwrapped, dt, s.angular_acceleration, s.heading_noise),
            t,
        )
        self._tracks[marker] = moved
        return moved.fix(marker)

    def _hold(
        self, marker: int, track: Track, sample: tuple[float, float, float, float]
    ) -> Fix | None:
        """Keep an outlier pending; enough consistent ones in a row move the track there."""
        s = self.settings
        pending = track.pending
        if pending:
            px, py, ph, pt = pending[-1]
            dt = max(sample[3] - pt, 1e-9)
            near = math.hypot(sample[0] - px, sample[1] - py) <= s.max_speed * dt + s.gate_slack
            turn = abs(math.remainder(sample[2] - ph, 2 * math.pi))
            if not near or turn > s.max_turn_rate * dt + s.heading_slack:
                pending = ()
        pending = (*pending, sample)
        if len(pending) >= s.confirm:
            x, y, heading, t = pending[-1]
            return self._restart(marker, x, y, heading, t)
        self._tracks[marker] = Track(track.x, track.y, track.heading, track.t, pending)
        return None

    def _restart(self, marker: int, x: float, y: float, heading: float, t: float) -> Fix:
        """Start a marker's track afresh at a measurement."""
        s = self.settings
        track = Track(
            AxisState.start(x, s.position_noise),
            AxisState.start(y, s.position_noise),
            AxisState.start(wrap(heading), s.heading_noise),
            t,
        )
        self._tracks[marker] = track
        return track.fix(marker)

    def fix(self, marker: int) -> Fix | None:
        """The marker's latest accepted fix, or None if it was never seen."""
        track = self._tracks.get(marker)
        return None if track is None else track.fix(marker)

    def age(self, marker: int, now: float) -> float | None:
        """Seconds since the marker's last accepted fix (None if never seen)."""
        track = self._tracks.get(marker)
        return None if track is None else max(0.0, now - track.t)

    def markers(self) -> tuple[int, ...]:
        """Every marker with a track, in id order."""
        return tuple(sorted(self._tracks))
