"""One robot in a world: servo targets in, core pose, motion, light-sensor pose and checks out."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from arena.vision.pose_filter import Fix
from sim.body.builder import BuiltBody
from sim.world.physics import PhysicsSettings
from sim.world.servo_models import IdealServo, substep_law
from sim.world.stability import JOINT_CHECK_EVERY, SimulationError, core_problem, joint_problem

FloatArray = NDArray[np.float64]
Vec3 = tuple[float, float, float]


class CoreMotion(NamedTuple):
    """The core's state in the world, as plain floats (read once per control tick)."""

    centre: Vec3  # m
    rotation: Sequence[float]  # the 3x3 rotation row by row (columns = core axes)
    velocity: Vec3  # of the centre, m/s
    angular: Vec3  # rad/s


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
        self._all_powered = False
        model = settings.servo_model
        self._ideal = model if isinstance(model, IdealServo) else None
        self._law = substep_law(model)
        ideal = self._ideal or IdealServo()
        self._position_gains = [ideal.position_gain] * len(active)
        self._velocity_gains = [ideal.velocity_gain] * len(active)
        unpowered: list[float | None] = [None] * len(active)
        self._latest = unpowered  # the last targets commanded (the firmware's pulses)
        # What the servos act on: the command of `latency_ticks` ticks ago (oldest first).
        self._in_flight: deque[list[float | None]] = deque(
            [unpowered] * (model.latency_ticks + 1), maxlen=model.latency_ticks + 1
        )
        # Core link frame = inertial frame composed with the inverse of its local offset.
        self._inertial_inverse = pb.invertTransform(*built.base_inertial)
        self._centre_offset = -np.asarray(built.base_inertial[0])  # link origin - com, link frame
        self._ticks = 0
        link, point, facing = built.layout.light_sensor or (0, np.zeros(3), np.array([0, 0, 1.0]))
        offset = point - built.layout.links[link].origin  # link frame = world rest axes
        self._light_sensor: tuple[int, Vec3, Vec3] = (
            link,
            (float(offset[0]), float(offset[1]), float(offset[2])),
            (float(facing[0]), float(facing[1]), float(facing[2])),
        )

    @property
    def hinge_count(self) -> int:
        """Number of active hinges (servos)."""
        return len(self.active_joints)

    def set_targets(self, targets: Sequence[float | None]) -> None:
        """Servo targets (rad, rest pose = 0) in channel order; None leaves a servo limp.

        They hold until the next call. With a sub-step servo model the world hands them to
        the servo law (after the model's latency) at every sub-step; with the ideal motor they
        go to PyBullet's position controller now.
        """
        if len(targets) != len(self.active_joints):
            raise ValueError(
                f"robot {self.name}: {len(targets)} targets for {len(self.active_joints)} hinges"
            )
        if self._law is not None:
            self._latest = list(targets)
            return
        self._position_control(targets)

    def begin_tick(self) -> None:
        """A control tick starts: the servos now act on the command of `latency_ticks` ago."""
        self._in_flight.append(self._latest)

    def drive_substep(self) -> None:
        """Apply the servo law for one physics sub-step (sub-step servo models only)."""
        law = self._law
        if law is None or not self.active_joints:
            return
        states = pb.getJointStates(self.body_id, self.active_joints, physicsClientId=self.client)
        velocities, forces = law.drive(
            self._in_flight[0], [s[0] for s in states], [s[1] for s in states]
        )
        pb.setJointMotorControlArray(
            self.body_id,
            self.active_joints,
            pb.VELOCITY_CONTROL,
            targetVelocities=velocities,
            forces=forces,
            physicsClientId=self.client,
        )

    @property
    def substep_servos(self) -> bool:
        """Whether the world must call `drive_substep` before each physics sub-step."""
        return self._law is not None

    def _position_control(self, targets: Sequence[float | None]) -> None:
        """The ideal motor: PyBullet's POSITION_CONTROL.

        A servo that was powered already gets its new target in one batched
        `setJointMotorControlArray` call; a servo that is switched on gets its whole
        position-control command (with the speed limit, which the array call cannot carry
        and PyBullet keeps across later commands) from `setJointMotorControl2`.
        """
        ideal = self._ideal
        assert ideal is not None
        powered = self._powered
        if self._all_powered and None not in targets:
            pb.setJointMotorControlArray(
                self.body_id,
                self.active_joints,
                pb.POSITION_CONTROL,
                targetPositions=targets,
                forces=self._torque,
                positionGains=self._position_gains,
                velocityGains=self._velocity_gains,
                physicsClientId=self.client,
            )
            return
        batch: list[int] = []
        batch_targets: list[float] = []
        for i, (joint, target) in enumerate(zip(self.active_joints, targets, strict=True)):
            if target is None:
                if powered[i]:
                    pb.setJointMotorControl2(
                        self.body_id,
                        joint,
                        pb.VELOCITY_CONTROL,
                        targetVelocity=0.0,
                        force=ideal.limp_friction_nm,
                        physicsClientId=self.client,
                    )
                    powered[i] = False
            elif powered[i]:
                batch.append(i)
                batch_targets.append(float(target))
            else:
                pb.setJointMotorControl2(
                    self.body_id,
                    joint,
                    pb.POSITION_CONTROL,
                    targetPosition=float(target),
                    force=self._torque[i],
                    positionGain=ideal.position_gain,
                    velocityGain=ideal.velocity_gain,
                    maxVelocity=self._speed[i],
                    physicsClientId=self.client,
                )
                powered[i] = True
        if batch:
            pb.setJointMotorControlArray(
                self.body_id,
                [self.active_joints[i] for i in batch],
                pb.POSITION_CONTROL,
                targetPositions=batch_targets,
                forces=[self._torque[i] for i in batch],
                positionGains=self._position_gains[: len(batch)],
                velocityGains=self._velocity_gains[: len(batch)],
                physicsClientId=self.client,
            )
        self._all_powered = all(powered)

    def core_frame(self) -> tuple[FloatArray, FloatArray]:
        """The core's centre (m) and rotation (columns = core axes) in the world."""
        position, orientation = pb.getBasePositionAndOrientation(
            self.body_id, physicsClientId=self.client
        )
        frame_pos, frame_orn = pb.multiplyTransforms(position, orientation, *self._inertial_inverse)
        return np.array(frame_pos), rotation_of(frame_orn)

    def core_state(self) -> CoreMotion:
        """Core centre, rotation, linear velocity of the centre and angular velocity (world)."""
        client = self.client
        position, orientation = pb.getBasePositionAndOrientation(
            self.body_id, physicsClientId=client
        )
        linear, angular = pb.getBaseVelocity(self.body_id, physicsClientId=client)
        frame_pos, frame_orn = pb.multiplyTransforms(position, orientation, *self._inertial_inverse)
        wx, wy, wz = angular
        rx, ry, rz = (
            frame_pos[0] - position[0],
            frame_pos[1] - position[1],
            frame_pos[2] - position[2],
        )
        velocity = (
            linear[0] + wy * rz - wz * ry,
            linear[1] + wz * rx - wx * rz,
            linear[2] + wx * ry - wy * rx,
        )
        return CoreMotion(frame_pos, pb.getMatrixFromQuaternion(frame_orn), velocity, (wx, wy, wz))

    def core_motion(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """`core_state` as arrays: centre, 3x3 rotation, velocity, angular velocity."""
        motion = self.core_state()
        return (
            np.array(motion.centre),
            np.array(motion.rotation).reshape(3, 3),
            np.array(motion.velocity),
            np.array(motion.angular),
        )

    def fix(self, t: float, motion: CoreMotion | None = None) -> Fix:
        """Ground truth for the tracker: the core's floor position and heading (core +x).

        Pass this tick's `core_state()` if it was read already.
        """
        if motion is None:
            centre, rotation = self.core_frame()
            heading = math.atan2(rotation[1, 0], rotation[0, 0])
            return Fix(self.marker, float(centre[0]), float(centre[1]), heading, t)
        m = motion.rotation
        return Fix(self.marker, motion.centre[0], motion.centre[1], math.atan2(m[3], m[0]), t)

    def joint_angles(self) -> FloatArray:
        """Every hinge's angle (rad), active and passive, in link order (none for a lone core)."""
        if not self.all_joints:  # PyBullet answers None for an empty joint list
            return np.zeros(0)
        states = pb.getJointStates(self.body_id, self.all_joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def servo_angles(self) -> FloatArray:
        """The active hinges' angles (rad) in channel order."""
        states = pb.getJointStates(self.body_id, self.active_joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def light_sensor(self, motion: CoreMotion | None = None) -> tuple[Vec3, Vec3]:
        """The light sensor's world position and facing (pass this tick's core state if known)."""
        link, offset, facing = self._light_sensor
        if link == 0:
            if motion is None:
                motion = self.core_state()
            (cx, cy, cz), m = motion.centre, motion.rotation
        else:
            state = pb.getLinkState(self.body_id, link - 1, physicsClientId=self.client)
            (cx, cy, cz), m = state[4], pb.getMatrixFromQuaternion(state[5])
        ox, oy, oz = offset
        fx, fy, fz = facing
        return (
            (
                cx + (m[0] * ox + m[1] * oy + m[2] * oz),
                cy + (m[3] * ox + m[4] * oy + m[5] * oz),
                cz + (m[6] * ox + m[7] * oy + m[8] * oz),
            ),
            (
                m[0] * fx + m[1] * fy + m[2] * fz,
                m[3] * fx + m[4] * fy + m[5] * fz,
                m[6] * fx + m[7] * fy + m[8] * fz,
            ),
        )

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
