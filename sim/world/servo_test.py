"""`python -m sim servo-test`: a one-hinge rig that measures a servo model as a bench would.

The rig is a core bolted to the world with one active hinge, no gravity (the horn free) and the
twin's own servo path (`SimRobot.set_targets`, the world's sub-step servo law). Measured:

- `no_load_60deg_s`: a 60 deg step (-30 -> +30 deg), from the horn's first movement (0.5 deg)
  to within 1 deg of the target, the datasheet's "operating speed"; `latency_s` is the time
  from the command to that first movement, `step_60deg_s` the whole step from the command;
- `no_load_speed_rad_s`: the fastest the horn turned in that step;
- `stall_torque_nm` and the torque-speed line: the servo spins a flywheel up from rest
  (tau = I d(omega)/dt at every sub-step), an inertial dynamometer; the torque at rest is the
  stall torque (the torque of a blocked horn), the rest of the run is the torque-speed line.

For `mg90s` the figures are compared with the datasheet at the hat's servo voltage.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass

import pybullet as pb

from genome.formats import parse_text
from sim.world.physics import PhysicsSettings
from sim.world.robot import SimRobot
from sim.world.scene import World
from sim.world.servo_models import MG90SServo

RIG_GENOME = "0 CoreComponent Rig 0\n\t0 ActiveHinge Servo 0\n"
SETTLE_S = 1.0
STEP_FROM_RAD = math.radians(-30.0)
STEP_TO_RAD = math.radians(30.0)
MOVING_RAD = math.radians(0.5)
ARRIVED_RAD = math.radians(1.0)
SPEED_FRACTIONS = (0.0, 0.2, 0.4, 0.6, 0.8)
LOAD_FROM_RAD = math.radians(-40.0)
LOAD_TO_RAD = math.radians(40.0)
LOAD_WINDOW_RAD = (math.radians(-20.0), math.radians(20.0))  # steady part of the move
MAX_STEP_S = 10.0
MAX_SETTLE_S = 30.0
REST_RAD_S = 1e-3
STALL_SPEED = 0.02  # of the no-load speed
DRIVING = 0.01  # of the strongest sample: a sample in which the motor drove the flywheel
FLYWHEEL_KG_M2 = 2e-3  # spins an MG90S up in about 0.1 s: 25 sub-steps of 4 ms


@dataclass(frozen=True)
class TorqueSpeedPoint:
    """One point of the measured line: the servo's torque at a speed."""

    torque_nm: float
    speed_rad_s: float


@dataclass(frozen=True)
class ServoTestResult:
    """What the rig measured for one servo model (and the datasheet's figures, for mg90s)."""

    servo: str
    no_load_60deg_s: float
    step_60deg_s: float
    latency_s: float
    no_load_speed_rad_s: float
    stall_torque_nm: float
    torque_speed: tuple[TorqueSpeedPoint, ...]
    datasheet: dict[str, float] | None

    def to_json(self) -> dict[str, object]:
        """For `--json`: figures rounded to what the rig resolves."""
        out = asdict(self)
        for key in ("no_load_60deg_s", "step_60deg_s", "latency_s"):
            out[key] = round(out[key], 4)
        for key in ("no_load_speed_rad_s", "stall_torque_nm"):
            out[key] = round(out[key], 4)
        out["torque_speed"] = [
            {"torque_nm": round(p.torque_nm, 4), "speed_rad_s": round(p.speed_rad_s, 3)}
            for p in self.torque_speed
        ]
        return out


def _rig(servo: str) -> tuple[World, SimRobot]:
    world = World(settings=PhysicsSettings(servo=servo))
    pb.setGravity(0.0, 0.0, 0.0, physicsClientId=world.client)
    robot = world.add_robot(parse_text(RIG_GENOME, "txt", "servo rig").genome.body, "rig")
    position, orientation = pb.getBasePositionAndOrientation(
        robot.body_id, physicsClientId=world.client
    )
    bolt = pb.createConstraint(
        robot.body_id,
        -1,
        -1,
        -1,
        pb.JOINT_FIXED,
        (0, 0, 0),
        (0, 0, 0),
        position,
        childFrameOrientation=orientation,
        physicsClientId=world.client,
    )
    pb.changeConstraint(bolt, maxForce=1e4, physicsClientId=world.client)
    return world, robot


def _angle_and_speed(world: World, robot: SimRobot) -> tuple[float, float]:
    state = pb.getJointState(robot.body_id, robot.active_joints[0], physicsClientId=world.client)
    return float(state[0]), float(state[1])


def _hold(world: World, robot: SimRobot, target: float, seconds: float) -> None:
    """Command `target` for `seconds`, then on until the horn rests (slow motors take long)."""
    ticks = 0
    while True:
        robot.set_targets([target])
        world.step(check=False)
        ticks += 1
        angle, speed = _angle_and_speed(world, robot)
        settled = abs(speed) < REST_RAD_S and abs(angle - target) < ARRIVED_RAD
        if ticks * world.settings.control_period_s >= seconds and settled:
            return
        if ticks * world.settings.control_period_s > MAX_SETTLE_S:
            raise RuntimeError(f"servo-test {world.settings.servo}: the horn does not settle")


def _step_response(servo: str) -> tuple[float, float, float, float]:
    """(from first movement to arrival, whole step, latency, peak speed) of the 60 deg step."""
    world, robot = _rig(servo)
    with world:
        _hold(world, robot, STEP_FROM_RAD, SETTLE_S)
        start_angle, _ = _angle_and_speed(world, robot)
        dt = world.settings.time_step_s
        t = 0.0
        moved_at: float | None = None
        peak = 0.0
        samples: list[float] = []

        def sample() -> None:
            samples.append(_angle_and_speed(world, robot)[0])

        while t < MAX_STEP_S:
            robot.set_targets([STEP_TO_RAD])
            samples.clear()
            world.step(check=False, before_substep=sample)
            sample()  # the state after the tick's last sub-step
            # Sub-step k's state is sampled before its step: index 0 is the tick's start.
            sub = dt if len(samples) > 2 else world.settings.control_period_s
            for k, angle in enumerate(samples[1:], start=1):
                now = t + k * sub
                speed = (angle - samples[k - 1]) / sub
                peak = max(peak, speed)
                if moved_at is None and angle - start_angle > MOVING_RAD:
                    moved_at = now - sub
                if STEP_TO_RAD - angle < ARRIVED_RAD:
                    assert moved_at is not None
                    return now - moved_at, now, moved_at, peak
            t += world.settings.control_period_s
    raise RuntimeError(f"servo-test {servo}: the 60 deg step did not arrive in {MAX_STEP_S} s")


def _flywheel_run(servo: str) -> list[TorqueSpeedPoint]:
    """Torque against speed while the servo spins a flywheel up: tau = I d(omega)/dt.

    The horn carries a flywheel (FLYWHEEL_KG_M2 about every axis, so its inertia about the
    hinge is known exactly), the servo is commanded 70 deg away from rest, and every sub-step
    gives one point: the speed and the torque that accelerated the flywheel. At rest that
    torque is the stall torque; along the way it is the torque-speed line.
    """
    world, robot = _rig(servo)
    with world:
        _hold(world, robot, LOAD_FROM_RAD, SETTLE_S)
        link = robot.active_joints[0]
        client = world.client
        mass = float(pb.getDynamicsInfo(robot.body_id, link, physicsClientId=client)[0])
        state = pb.getLinkState(robot.body_id, link, physicsClientId=client)
        lever = [c - o for c, o in zip(state[0], state[4], strict=True)]
        joint = robot.layout.links[link + 1].joint
        assert joint is not None
        along = sum(v * float(a) for v, a in zip(lever, joint.axis, strict=True))
        off_axis2 = sum(v * v for v in lever) - along * along
        pb.changeDynamics(
            robot.body_id,
            link,
            localInertiaDiagonal=[FLYWHEEL_KG_M2] * 3,
            physicsClientId=client,
        )
        inertia = FLYWHEEL_KG_M2 + mass * off_axis2  # parallel axes
        dt = world.settings.time_step_s
        speeds: list[float] = []

        def sample() -> None:
            speeds.append(_angle_and_speed(world, robot)[1])

        points: list[TorqueSpeedPoint] = []
        t = 0.0
        while t < MAX_STEP_S:
            robot.set_targets([LOAD_TO_RAD])
            speeds.clear()
            world.step(check=False, before_substep=sample)
            sample()
            sub = dt if len(speeds) > 2 else world.settings.control_period_s
            for before, after in itertools.pairwise(speeds):
                points.append(TorqueSpeedPoint(inertia * (after - before) / sub, before))
            t += world.settings.control_period_s
            if _angle_and_speed(world, robot)[0] > LOAD_WINDOW_RAD[1]:
                break
        return points


def _line_points(points: list[TorqueSpeedPoint], top_speed: float) -> tuple[TorqueSpeedPoint, ...]:
    """The driving samples nearest 0, 20, ... 80 % of the no-load speed (each once)."""
    strongest = max(p.torque_nm for p in points)
    driving = [p for p in points if p.torque_nm > DRIVING * strongest]
    chosen: list[TorqueSpeedPoint] = []
    for fraction in SPEED_FRACTIONS:
        wanted = fraction * top_speed
        nearest = min(driving, key=lambda p: abs(p.speed_rad_s - wanted))
        if nearest not in chosen:
            chosen.append(nearest)
    return tuple(chosen)


def servo_test(servo: str) -> ServoTestResult:
    """Run every measurement of the rig for one servo model."""
    free_s, step_s, latency_s, peak = _step_response(servo)
    spin_up = _flywheel_run(servo)
    # At rest (below 2 % of the no-load speed): the stall torque.
    stall = max(p.torque_nm for p in spin_up if abs(p.speed_rad_s) <= STALL_SPEED * peak)
    points = _line_points(spin_up, peak)
    datasheet = None
    if servo == "mg90s":
        model = MG90SServo()
        free = model.no_load_speed_rad_s
        datasheet = {
            "voltage_v": model.voltage_v,
            "no_load_60deg_s": math.radians(60.0) / free,
            "no_load_speed_rad_s": free,
            "stall_torque_nm": model.stall_torque_nm,
        }
    return ServoTestResult(servo, free_s, step_s, latency_s, peak, stall, points, datasheet)
