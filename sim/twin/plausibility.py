"""Is a gait physically plausible? Per-tick checks of one robot, summed up per evaluation.

A learner in a simulator finds exploits (bodies thrown into the air, limbs whipped through
their limits, feet skating): a gait that no real 9 g servo survives. Each evaluation record of
`sim learn` and of every study carries these figures, so such gaits can be seen and filtered:

- `airborne_fraction`: share of ticks in which no part of the robot touched the floor;
- `max_core_height_m`: the highest the core's centre got;
- `max_overshoot_deg`: the farthest any hinge (active or passive) went past its limit;
- `slip_fraction`: share of the floor's normal force carried by sliding contacts, those whose
  friction force is at the friction cone (|f_t| >= 0.98 mu N, Coulomb: a contact slides
  exactly when static friction cannot hold it), summed over the ticks.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import pybullet as pb

from sim.world.robot import SimRobot

SLIDING = 0.98  # of mu N: the friction force of a sliding contact (the solver's tolerance)


@dataclass(frozen=True)
class Plausibility:
    """The figures of one evaluation (see the module docstring)."""

    airborne_fraction: float
    max_core_height_m: float
    max_overshoot_deg: float
    slip_fraction: float

    def to_json(self) -> dict[str, float]:
        """Rounded for records."""
        return {key: round(value, 4) for key, value in asdict(self).items()}


class PlausibilityMonitor:
    """Samples one robot once per control tick; `take()` gives the figures since the last take."""

    def __init__(self, robot: SimRobot, floor: int, friction: float) -> None:
        self.robot = robot
        self.floor = floor
        self.friction = friction  # Bullet multiplies the two surfaces' coefficients
        self._reset()

    def _reset(self) -> None:
        self._ticks = 0
        self._airborne = 0
        self._height = -math.inf
        self._overshoot = 0.0
        self._normal = 0.0
        self._sliding = 0.0

    def sample(self) -> None:
        """Record this tick's state (after the physics step)."""
        robot = self.robot
        client = robot.client
        self._ticks += 1
        centre = robot.core_state().centre
        self._height = max(self._height, centre[2])
        worst = self._overshoot
        for angle, (low, high) in zip(robot.joint_angles(), robot.joint_limits, strict=True):
            past = max(low - angle, angle - high)
            if past > worst:
                worst = past
        self._overshoot = worst
        contacts = pb.getContactPoints(
            bodyA=robot.body_id, bodyB=self.floor, physicsClientId=client
        )
        if not contacts:
            self._airborne += 1
            return
        limit = SLIDING * self.friction
        for contact in contacts:
            normal = contact[9]
            if normal <= 0.0:
                continue
            self._normal += normal
            if math.hypot(contact[10], contact[12]) >= limit * normal:
                self._sliding += normal

    def take(self) -> Plausibility:
        """The figures since the last take (or since the start), then start anew."""
        ticks = max(self._ticks, 1)
        figures = Plausibility(
            airborne_fraction=self._airborne / ticks,
            max_core_height_m=self._height if self._ticks else 0.0,
            max_overshoot_deg=math.degrees(max(self._overshoot, 0.0)),
            slip_fraction=self._sliding / self._normal if self._normal > 0.0 else 0.0,
        )
        self._reset()
        return figures
