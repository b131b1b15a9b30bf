"""One robot in a world: servo targets in, core pose, motion, light-sensor pose and checks out."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from arena.fix import Fix
from sim.body_builder import BuiltBody
from sim.physics import PhysicsSettings
from sim.stability import JOINT_CHECK_EVERY, SimulationError, core_problem, joint_problem

FloatArray = NDArray[np.float64]


def rotation_of(quaternion: Sequence[float]) -> FloatArray:
    """The 3x3 rotation matrix of an (x, y, z, w) quaternion."""
    return np.array(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)


class SimRobot:
    """A built body with its hinge joints in servo-channel order."""

    def __init__(
        self, name: str, marker: int, built: BuiltBody, client: int, settings: PhysicsSettings
    ) -> None:
        self.name = name
        self.marker = marker
        self.body_id = built.body_id
        self.layout = built.layout
        self.client = client
        self.settings = settings
        links = built.layout.links
        self.active_joints = [link.index - 1 for link in built.layout.active_links()]
        self.all_joints = [link.index - 1 for link in links[1:]]
        joints = [link.joint for link in links[1:] if link.joint is not None]
        self.joint_names = [j.part_id for j in joints]
        self.joint_limits = [(j.lower, j.upper) for j in joints]
        active = [link.joint for link in built.layout.active_links() if link.joint is not None]
        self._torque = [j.torque_nm for j in active]
        self._speed = [j.speed_rad_s for j in active]
        self._powered = [False] * len(active)
        # Core link frame = inertial frame composed with the inverse of its local offset.
        self._inertial_inverse = pb.invertTransform(*built.base_inertial)
        self._centre_offset = -np.asarray(built.base_inertial[0])  # link origin - com, link frame
        self._ticks = 0

    @property
    def hinge_count(self) -> int:
        """Number of active hinges (servos)."""
        return len(self.active_joints)

    def set_targets(self, targets: Sequence[float | None]) -> None:
        """Servo targets (rad, rest pose = 0) in channel order; None leaves a servo limp."""
        if len(targets) != len(self.active_joints):
            raise ValueError(
                f"robot {self.name}: {len(targets)} targets for {len(self.active_joints)} hinges"
            )
        s = self.settings
        for i, (joint, target) in enumerate(zip(self.active_joints, targets, strict=True)):
            if target is None:
                if self._powered[i]:
                    pb.setJointMotorControl2(
                        self.body_id,
                        joint,
                        pb.VELOCITY_CONTROL,
                        targetVelocity=0.0,
                        force=s.limp_friction_nm,
                        physicsClientId=self.client,
                    )
                    self._powered[i] = False
                continue
            pb.setJointMotorControl2(
                self.body_id,
                joint,
                pb.POSITION_CONTROL,
                targetPosition=float(target),
                force=self._torque[i],
                positionGain=s.position_gain,
                velocityGain=s.velocity_gain,
                maxVelocity=self._speed[i],
                physicsClientId=self.client,
            )
            self._powered[i] = True

    def core_frame(self) -> tuple[FloatArray, FloatArray]:
        """The core's centre (m) and rotation (columns = core axes) in the world."""
        position, orientation = pb.getBasePositionAndOrientation(
            self.body_id, physicsClientId=self.client
        )
        frame_pos, frame_orn = pb.multiplyTransforms(position, orientation, *self._inertial_inverse)
        return np.array(frame_pos), rotation_of(frame_orn)

    def core_motion(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Core centre, rotation, linear velocity of the centre and angular velocity (world)."""
        position, orientation = pb.getBasePositionAndOrientation(
            self.body_id, physicsClientId=self.client
        )
        linear, angular = pb.getBaseVelocity(self.body_id, physicsClientId=self.client)
        frame_pos, frame_orn = pb.multiplyTransforms(position, orientation, *self._inertial_inverse)
        wx, wy, wz = angular
        rx, ry, rz = (
            frame_pos[0] - position[0],
            frame_pos[1] - position[1],
            frame_pos[2] - position[2],
        )
        velocity = np.array(
            (
                linear[0] + wy * rz - wz * ry,
                linear[1] + wz * rx - wx * rz,
                linear[2] + wx * ry - wy * rx,
            )
        )
        return np.array(frame_pos), rotation_of(frame_orn), velocity, np.array(angular)

    def fix(self, t: float) -> Fix:
        """Ground truth for the tracker: the core's floor position and heading (core +x)."""
        centre, rotation = self.core_frame()
        heading = math.atan2(rotation[1, 0], rotation[0, 0])
        return Fix(self.marker, float(centre[0]), float(centre[1]), heading, t)

    def joint_angles(self) -> FloatArray:
        """Every hinge's angle (rad), active and passive, in link order."""
        states = pb.getJointStates(self.body_id, self.all_joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def servo_angles(self) -> FloatArray:
        """The active hinges' angles (rad) in channel order."""
        states = pb.getJointStates(self.body_id, self.active_joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def light_sensor(
        self, core: tuple[FloatArray, FloatArray] | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """The light sensor's world position and facing (pass the core frame if known)."""
        link, point, facing = self.layout.light_sensor or (0, np.zeros(3), np.array([0, 0, 1.0]))
        origin = self.layout.links[link].origin
        if link == 0:
            centre, rotation = core if core is not None else self.core_frame()
        else:
            state = pb.getLinkState(self.body_id, link - 1, physicsClientId=self.client)
            centre, rotation = np.array(state[4]), rotation_of(state[5])
        return centre + rotation @ (point - origin), rotation @ facing

    def place(self, x: float, y: float, heading: float) -> None:
        """Teleport the robot (at rest, joints kept) so its core centre is over (x, y)."""
        centre, rotation = self.core_frame()
        position, orientation = pb.getBasePositionAndOrientation(
            self.body_id, physicsClientId=self.client
        )
        turn = heading - math.atan2(rotation[1, 0], rotation[0, 0])
        spin = (0.0, 0.0, math.sin(turn / 2), math.cos(turn / 2))
        relative = np.array(position) - centre
        new_pos, _ = pb.multiplyTransforms((0, 0, 0), spin, relative.tolist(), (0, 0, 0, 1))
        _, new_orn = pb.multiplyTransforms((0, 0, 0), spin, (0, 0, 0), orientation)
        target = (x + new_pos[0], y + new_pos[1], position[2])
        pb.resetBasePositionAndOrientation(
            self.body_id, target, new_orn, physicsClientId=self.client
        )
        pb.resetBaseVelocity(self.body_id, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def check(self, t: float) -> None:
        """Raise SimulationError if this robot's state is broken."""
        position, _ = pb.getBasePositionAndOrientation(self.body_id, physicsClientId=self.client)
        linear, _ = pb.getBaseVelocity(self.body_id, physicsClientId=self.client)
        problem = core_problem(position, linear)
        self._ticks += 1
        if problem is None and self.all_joints and self._ticks % JOINT_CHECK_EVERY == 0:
            problem = joint_problem(
                self.joint_angles().tolist(), self.joint_limits, self.joint_names
            )
        if problem is not None:
            raise SimulationError(self.name, t, problem)

    def remove(self) -> None:
        """Take the robot out of its world."""
        pb.removeBody(self.body_id, physicsClientId=self.client)
