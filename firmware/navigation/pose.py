"""Floor poses and the constant body-frame motion ("twist") a periodic gait makes."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

# Below this heading change (rad) a window's motion is taken as straight (no division by it).
STRAIGHT_RAD = 1e-6


def finite_fields(value: Any, names: tuple[str, ...]) -> tuple[float, ...] | None:
    """The named fields of a JSON object as floats, or None unless all are finite numbers."""
    if not isinstance(value, dict):
        return None
    numbers = [value.get(name) for name in names]
    if not all(
        isinstance(n, int | float) and not isinstance(n, bool) and math.isfinite(n) for n in numbers
    ):
        return None
    return tuple(float(n) for n in numbers)  # type: ignore[arg-type]


@dataclass(frozen=True, slots=True)
class Pose:
    """Where a robot's marker is on the floor (m) and which way its +x points (rad, CCW)."""

    x: float
    y: float
    heading: float

    def to_json(self) -> dict[str, float]:
        """{"x", "y", "heading"} as the arena's API writes a pose."""
        return {"x": self.x, "y": self.y, "heading": self.heading}

    @classmethod
    def from_json(cls, value: Any) -> Pose | None:
        """A pose from {"x", "y", "heading"} (finite numbers), or None when it is not one."""
        numbers = finite_fields(value, ("x", "y", "heading"))
        return None if numbers is None else cls(*numbers)

    def bearing_to(self, x: float, y: float) -> float:
        """Direction of a floor point from here, in this pose's body frame (rad, (-pi, pi])."""
        return math.remainder(math.atan2(y - self.y, x - self.x) - self.heading, math.tau)

    def distance_to(self, x: float, y: float) -> float:
        """Floor distance (m) to a point."""
        return math.hypot(x - self.x, y - self.y)

    def moved(self, twist: Twist, seconds: float) -> Pose:
        """Where a robot playing a gait of this twist for `seconds` ends up (an arc)."""
        turn = twist.turn_rad_s * seconds
        if abs(turn) < STRAIGHT_RAD:
            bx, by = twist.forward_m_s * seconds, twist.left_m_s * seconds
        else:
            k = seconds / turn  # integral of R(w t) dt = (1/w) [[s, c-1], [1-c, s]]
            s, c = math.sin(turn), math.cos(turn)
            bx = k * (s * twist.forward_m_s + (c - 1.0) * twist.left_m_s)
            by = k * ((1.0 - c) * twist.forward_m_s + s * twist.left_m_s)
        ch, sh = math.cos(self.heading), math.sin(self.heading)
        return Pose(
            self.x + ch * bx - sh * by,
            self.y + sh * bx + ch * by,
            math.remainder(self.heading + turn, math.tau),
        )


@dataclass(frozen=True, slots=True)
class Twist:
    """A gait's motion in its own start frame: forward (+x) and left (+y) speed (m/s) and
    turning rate (rad/s, CCW), taken as constant over the gait's cycles."""

    forward_m_s: float
    left_m_s: float
    turn_rad_s: float

    @property
    def speed_m_s(self) -> float:
        """How fast the gait walks (m/s), whichever way."""
        return math.hypot(self.forward_m_s, self.left_m_s)

    @property
    def direction(self) -> float:
        """Which way it walks at its start, in the body frame (rad)."""
        return math.atan2(self.left_m_s, self.forward_m_s)

    @classmethod
    def between(cls, start: Pose, end: Pose, seconds: float) -> Twist:
        """The constant twist that takes `start` to `end` in `seconds` (the inverse of
        Pose.moved; a window's heading change is taken as less than half a turn)."""
        if not seconds > 0.0:
            raise ValueError(f"Twist.between: a window of {seconds} s")
        dx, dy = end.x - start.x, end.y - start.y
        ch, sh = math.cos(start.heading), math.sin(start.heading)
        bx, by = ch * dx + sh * dy, -sh * dx + ch * dy  # displacement in the start frame
        turn = math.remainder(end.heading - start.heading, math.tau)
        if abs(turn) < STRAIGHT_RAD:
            return cls(bx / seconds, by / seconds, 0.0)
        s, c = math.sin(turn), math.cos(turn)
        det = s * s + (1.0 - c) ** 2  # of [[s, c-1], [1-c, s]], > 0 for a turn in (0, 2 pi)
        scale = turn / (seconds * det)
        return cls(
            scale * (s * bx + (1.0 - c) * by),
            scale * ((c - 1.0) * bx + s * by),
            turn / seconds,
        )

    def blended(self, other: Twist, weight: float) -> Twist:
        """This twist moved `weight` (0..1) of the way to `other`."""
        return Twist(
            self.forward_m_s + weight * (other.forward_m_s - self.forward_m_s),
            self.left_m_s + weight * (other.left_m_s - self.left_m_s),
            self.turn_rad_s + weight * (other.turn_rad_s - self.turn_rad_s),
        )

    def to_json(self) -> list[float]:
        """[forward, left, turn] (m/s, m/s, rad/s)."""
        return [self.forward_m_s, self.left_m_s, self.turn_rad_s]
