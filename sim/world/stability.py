"""Blow-up detection: a simulation that goes wrong is reported with the robot and the time.

Checked every control tick on the core (NaN, flying off: above 1 m or faster than 10 m/s,
fallen through the floor) and every few ticks on the joints (farther than 0.35 rad outside
their limits: the solver has let a hinge come apart).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

MAX_CORE_HEIGHT_M = 1.0
MIN_CORE_HEIGHT_M = -0.1
MAX_SPEED_M_S = 10.0
JOINT_SLACK_RAD = 0.35
JOINT_CHECK_EVERY = 5  # ticks


class SimulationError(RuntimeError):
    """The physics went wrong: names the robot, the simulation time and what was seen."""

    def __init__(self, robot: str, t: float, reason: str) -> None:
        super().__init__(f"simulation blew up: robot {robot} at t={t:.3f} s: {reason}")
        self.robot = robot
        self.t = t
        self.reason = reason


def core_problem(position: Sequence[float], velocity: Sequence[float]) -> str | None:
    """What is wrong with the core's state, or None."""
    if not all(math.isfinite(v) for v in (*position, *velocity)):
        return f"NaN or infinite state (position {list(position)}, velocity {list(velocity)})"
    if position[2] > MAX_CORE_HEIGHT_M:
        return f"core at height {position[2]:.2f} m (flew off)"
    if position[2] < MIN_CORE_HEIGHT_M:
        return f"core at height {position[2]:.2f} m (fell through the floor)"
    speed = math.sqrt(sum(v * v for v in velocity))
    if speed > MAX_SPEED_M_S:
        return f"core moves at {speed:.1f} m/s"
    return None


def joint_problem(
    angles: Sequence[float], limits: Sequence[tuple[float, float]], names: Sequence[str]
) -> str | None:
    """The first joint far outside its limits (or not finite), or None."""
    for angle, (low, high), name in zip(angles, limits, names, strict=True):
        if not math.isfinite(angle):
            return f"joint {name} angle is {angle}"
        if angle < low - JOINT_SLACK_RAD or angle > high + JOINT_SLACK_RAD:
            return (
                f"joint {name} at {math.degrees(angle):.0f} deg, limits "
                f"{math.degrees(low):.0f}..{math.degrees(high):.0f} deg"
            )
    return None
