"""The arena operator's one job in a run: put a robot that lies on its back or side upright.

docs/arena-setup.md tells the lab to right a robot by hand when it flips (its marker is then
out of the camera's sight and its light sensor faces away from the LEDs, so it can neither
be tracked nor become fertile). `Righter` does the same in the twin: a robot whose core's up
axis has been tilted more than `TILT_LIMIT_DEG` from vertical for `DELAY_S` seconds is lifted
and set down upright where it lay, facing the way its core faced, joints at rest. The run
reports every righting: it is an intervention, not physics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from sim.world.robot import SimRobot

TILT_LIMIT_DEG = 75.0
DELAY_S = 15.0


@dataclass(frozen=True)
class Righting:
    """One intervention: when, where, and how far the core was tilted."""

    t: float
    x: float
    y: float
    tilt_deg: float


def tilt_deg(robot: SimRobot) -> float:
    """Angle between the core's up axis and the world's vertical."""
    _, rotation = robot.core_frame()
    return math.degrees(math.acos(max(-1.0, min(1.0, float(rotation[2, 2])))))


class Righter:
    """Watches one robot; `check(t)` rights it after `delay_s` of lying tilted past the limit."""

    def __init__(
        self, robot: SimRobot, limit_deg: float = TILT_LIMIT_DEG, delay_s: float = DELAY_S
    ) -> None:
        self.robot = robot
        self.limit_deg = limit_deg
        self.delay_s = delay_s
        self.since: float | None = None
        self.history: list[Righting] = []
        client = robot.client
        # The pose the robot was built in (upright, joints at rest): righting restores it.
        base_position, base_orientation = pb.getBasePositionAndOrientation(
            robot.body_id, physicsClientId=client
        )
        centre, rotation = robot.core_frame()
        self._heading0 = math.atan2(rotation[1, 0], rotation[0, 0])
        self._offset = np.asarray(base_position) - centre
        self._height = float(centre[2])
        self._orientation = base_orientation

    def check(self, t: float) -> Righting | None:
        """Right the robot if it has lain tilted for long enough; the righting, or None."""
        tilt = tilt_deg(self.robot)
        if tilt <= self.limit_deg:
            self.since = None
            return None
        if self.since is None:
            self.since = t
        if t - self.since < self.delay_s:
            return None
        centre, rotation = self.robot.core_frame()
        self._set_upright(float(centre[0]), float(centre[1]), _heading(rotation))
        self.since = None
        event = Righting(t, float(centre[0]), float(centre[1]), tilt)
        self.history.append(event)
        return event

    def _set_upright(self, x: float, y: float, heading: float) -> None:
        robot, client = self.robot, self.robot.client
        turn = heading - self._heading0
        spin = (0.0, 0.0, math.sin(turn / 2), math.cos(turn / 2))
        offset, _ = pb.multiplyTransforms((0, 0, 0), spin, self._offset.tolist(), (0, 0, 0, 1))
        _, orientation = pb.multiplyTransforms((0, 0, 0), spin, (0, 0, 0), self._orientation)
        position = (x + offset[0], y + offset[1], self._height + offset[2])
        pb.resetBasePositionAndOrientation(
            robot.body_id, position, orientation, physicsClientId=client
        )
        pb.resetBaseVelocity(robot.body_id, (0, 0, 0), (0, 0, 0), physicsClientId=client)
        for joint in robot.all_joints:
            pb.resetJointState(robot.body_id, joint, 0.0, 0.0, physicsClientId=client)


def _heading(rotation: np.ndarray) -> float:
    """The direction the core faces on the floor (its x axis, or its up axis when that lies
    flat, as for a robot on its side facing along x)."""
    x_axis = rotation[:, 0]
    if math.hypot(x_axis[0], x_axis[1]) > 0.2:
        return math.atan2(x_axis[1], x_axis[0])
    up = rotation[:, 2]
    return math.atan2(up[1], up[0])
