"""Learning a gait for a heading the repertoire lacks (the thesis's ch. 6, directed locomotion).

A robot's learned gaits may all walk along one axis of its body and hardly turn (the
listing-spider's walk at 0 and 180 degrees of its frame and turn under 0.2 deg/s): the
mating area is then reachable only along that axis. When the target lies in such a gap, the
robot learns a gait for the heading it needs, in its own frame: ch. 6's directed locomotion,
whose target direction is "an angle with respect to the initial orientation of the robot at
T0" (§6.3). The reward is eq. 5.3's form on eq. 6.2's projection: (100 x the window's
displacement along that heading / duration)^6, 0 when it walks the other way (RL PoWER ranks
rewards >= 0).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from firmware.navigation.planner import PlannerSettings, time_to_go
from firmware.navigation.pose import Pose
from firmware.navigation.repertoire import Repertoire

# The target lies in a gap when the repertoire's best way there takes more than this many
# times as long as its fastest gait walking straight at it: walking 60 degrees off or worse.
GAP_FACTOR = 2.0


def heading_reward(start: Pose, end: Pose, seconds: float, bearing: float) -> float:
    """(100 x speed along `bearing`, rad in the start pose's frame, in m/s)^6, at least 0."""
    direction = start.heading + bearing
    along = (end.x - start.x) * math.cos(direction) + (end.y - start.y) * math.sin(direction)
    return (100.0 * max(0.0, along) / seconds) ** 6


def gap_bearing(
    repertoire: Repertoire, pose: Pose, x: float, y: float, settings: PlannerSettings
) -> float | None:
    """The bearing of (x, y) in the robot's frame (rad, (-pi, pi]) when the repertoire's best
    way there is more than GAP_FACTOR times slower than its fastest gait walked straight at
    it; None when it is not, or nothing walks yet."""
    fastest = max((g.twist.speed_m_s for g in repertoire.gaits), default=0.0)
    if fastest < settings.min_speed_m_s:
        return None
    ideal = pose.distance_to(x, y) / fastest
    if time_to_go(repertoire, pose, x, y, settings) <= GAP_FACTOR * ideal:
        return None
    return pose.bearing_to(x, y)


def best_along(repertoire: Repertoire, bearing: float) -> int:
    """The gait that walks fastest along `bearing` (its speed's share that way), which a
    heading phase's learner starts from: the thesis's initial gaits stand nearly still, and a
    gait that already walks makes the phase's first windows count."""
    return max(
        range(len(repertoire.gaits)),
        key=lambda i: (
            repertoire.gaits[i].twist.speed_m_s
            * math.cos(repertoire.gaits[i].twist.direction - bearing)
        ),
    )


@dataclass(frozen=True)
class HeadingPhase:
    """A heading being learned: its bearing in the robot's frame (rad), the windows left and
    the number of the phase (its learner's seed offset). Its learner is the navigator's."""

    bearing: float
    windows_left: int
    number: int

    def to_json(self) -> dict[str, Any]:
        """Its checkpoint JSON."""
        return asdict(self)

    @classmethod
    def from_json(cls, value: Any, where: str) -> HeadingPhase:
        """A phase from its checkpoint JSON; ValueError naming `where` when it is not one."""
        if not isinstance(value, dict):
            raise ValueError(f"{where}: expected a heading phase object")
        bearing, left, number = value.get("bearing"), value.get("windows_left"), value.get("number")
        if not isinstance(bearing, int | float) or not math.isfinite(bearing):
            raise ValueError(f"{where}.bearing: expected a finite number, got {bearing!r}")
        for name, count in (("windows_left", left), ("number", number)):
            if not isinstance(count, int) or count < 0:
                raise ValueError(f"{where}.{name}: expected an integer >= 0, got {count!r}")
        assert isinstance(left, int) and isinstance(number, int)
        return cls(float(bearing), left, number)
