"""Servo models of the twin: how a hinge's servo turns its commanded angle into joint torque.

Selected by name (`--servo NAME`, study configs, `PhysicsSettings.servo`):

- `mg90s` (default): the robot's real servo, an analog hobby servo. Its controller drives the
  motor with a duty u = clip(error / band, -1, 1) (zero inside the dead band), and the DC
  motor behind the gears gives torque tau = tau_stall (u - omega / omega_no_load): the
  datasheet's torque-speed line at the hat's servo voltage. A new pulse width takes effect one
  50 Hz PWM frame later; an unpowered servo is held only by its gear friction.
- `revolve`: the motor of the simulator the thesis used (Revolve's PositionMotor on Gazebo /
  ODE): joint velocity target P (target - angle), torque limited to the RoboGen servo's.
- `ideal`: this twin's first motor, PyBullet's POSITION_CONTROL (kp 0.3, kd 1, 0.177 N m,
  5.24 rad/s), kept so older runs can be reproduced.

`mg90s` and `revolve` (`SubstepServo`) apply their law at every physics sub-step as a velocity
motor with a force limit: PyBullet's velocity motor is an implicit constraint, so the
torque-speed line is integrated stably although the links' inertia is tiny (a torque computed
from the previous sub-step's speed would make the back-EMF damping explode at a 4 ms step).
The motor reaches the line's speed u omega_no_load with at most the line's torque at the
present speed, tau_stall |u - omega / omega_no_load|. Sources of every constant: sim/README.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

from genome.parts import MG90S

# The hat's servo rail (hardware/hat-pcb/README.md: U2, 5-6 V; 5 V unless the module's
# dropout allows more).
HAT_SERVO_VOLTAGE_V = 5.0


class ServoModel(Protocol):
    """What every servo model says about itself."""

    @property
    def name(self) -> str: ...

    @property
    def latency_ticks(self) -> int:
        """Control ticks between a command and the servo acting on it."""
        ...

    @property
    def unpowered_friction_nm(self) -> float:
        """The friction torque that holds an unpowered servo's horn."""
        ...

    @property
    def armature_kg_m2(self) -> float:
        """The motor's and gears' inertia as felt at the output shaft (on the hinge axis)."""
        ...


class SubstepServo(ServoModel, Protocol):
    """A servo law the world applies before every physics sub-step (velocity motor + force)."""

    def drive(
        self,
        targets: Sequence[float | None],
        angles: Sequence[float],
        speeds: Sequence[float],
    ) -> tuple[list[float], list[float]]:
        """Velocity targets (rad/s) and force limits (N m) for the joints; None = unpowered."""
        ...


@dataclass(frozen=True)
class MG90SServo:
    """TowerPro MG90S on the hat's servo rail: proportional band, dead band, torque-speed line."""

    voltage_v: float = HAT_SERVO_VOLTAGE_V
    # Error (rad) at which the controller gives full drive. No measured figure was found for
    # the MG90S (sim/README.md): 5 deg is what hobby-servo teardowns describe (full drive
    # "until the last few degrees"), and it is the one constant `sim servo-test` shows.
    band_rad: float = math.radians(5.0)
    # Gear friction (N m) that holds an unpowered horn or one inside the dead band. No
    # measurement was found; 0.02 N m is about 11 % of the stall torque (an estimate).
    gear_friction_nm: float = 0.02
    latency_ticks: int = 1  # one 20 ms PWM frame
    _line: tuple[float, float] = field(init=False, repr=False, compare=False)
    # The rotor and gear train as felt at the horn, N^2 J_rotor: no datasheet gives it. The
    # MG90S's 100 rpm output behind a micro motor's 15,000-20,000 rpm is N = 150-200; a 6-7 mm
    # brushed rotor is about 1e-9-3e-9 kg m^2 (0.01-0.03 g cm^2): 2e-5-1.2e-4, so 4e-5 sits
    # in the lower half. Bullet has no joint armature, so it is added to the hinge's child link
    # about the hinge axis; without it a bare 3.3 g hinge end (5e-7 kg m^2) on a 0.3 kg body
    # is a 1:1000 inertia ratio that the solver cannot hold against contacts (sim/README.md).
    armature_kg_m2: float = 4e-5

    name = "mg90s"

    @property
    def unpowered_friction_nm(self) -> float:
        """The gears' friction."""
        return self.gear_friction_nm

    def __post_init__(self) -> None:
        low, high = MG90S.datasheet.voltages_v
        if not low - 0.5 <= self.voltage_v <= high + 0.5:
            raise ValueError(f"mg90s servo: {self.voltage_v} V is outside its rated {low}-{high} V")
        if not self.band_rad > 0.0 or self.gear_friction_nm < 0.0 or self.latency_ticks < 0:
            raise ValueError("mg90s servo: band > 0, gear friction >= 0 and latency >= 0")
        # The line at this voltage, worked out once (drive runs at every sub-step).
        object.__setattr__(self, "_line", MG90S.datasheet.at(self.voltage_v))

    @property
    def stall_torque_nm(self) -> float:
        """At this voltage (datasheet line)."""
        return MG90S.datasheet.at(self.voltage_v)[0]

    @property
    def no_load_speed_rad_s(self) -> float:
        """At this voltage (datasheet line)."""
        return MG90S.datasheet.at(self.voltage_v)[1]

    @property
    def dead_band_rad(self) -> float:
        """Half the datasheet's dead band width, as an angle of the servo's own pulse map."""
        sheet = MG90S.datasheet
        return 0.5 * sheet.dead_band_us / sheet.pulse_us_per_rad

    def drive(
        self,
        targets: Sequence[float | None],
        angles: Sequence[float],
        speeds: Sequence[float],
    ) -> tuple[list[float], list[float]]:
        """The torque-speed line as a velocity motor with a speed-dependent force limit."""
        stall, free = self._line
        dead, band, friction = self.dead_band_rad, self.band_rad, self.gear_friction_nm
        velocities: list[float] = []
        forces: list[float] = []
        for target, angle, speed in zip(targets, angles, speeds, strict=True):
            if target is None:  # no pulses: the motor is off, the gears hold
                velocities.append(0.0)
                forces.append(friction)
                continue
            error = target - angle
            if -dead <= error <= dead:  # no drive: back-EMF braking and gear friction
                velocities.append(0.0)
                forces.append(friction + stall * abs(speed) / free)
                continue
            drive = error / band
            drive = -1.0 if drive < -1.0 else (1.0 if drive > 1.0 else drive)
            velocities.append(drive * free)
            forces.append(stall * abs(drive - speed / free))
        return velocities, forces


@dataclass(frozen=True)
class RevolveServo:
    """Revolve's PositionMotor (Gazebo/ODE) with RoboGen's servo limits, as the thesis ran it.

    ElteHupkes/revolve@70e6532 cpp/revolve/gazebo/motors/PositionMotor.cpp L111-114: the
    joint's velocity target is the PID output on the position error; revolve/angle/robogen/
    constants.py: SERVO_POSITION_PID P 0.9, I 0, D 0 (L35-40), MAX_SERVO_TORQUE 1.8 * 9.81 /
    100 N m as the motor's fmax (L8), MAX_SERVO_VELOCITY 50 rpm as the joint limit (L14).
    Gazebo re-commanded it at the controller's 8 Hz; here the law runs at every sub-step.
    """

    p_gain: float = 0.9  # (rad/s) per rad
    max_torque_nm: float = 1.8 * 9.81 / 100.0
    max_velocity_rad_s: float = (50.0 / 60.0) * 2.0 * math.pi
    latency_ticks: int = 0
    # Revolve's ODE joints had none; in Bullet the mg90s's estimate keeps bare hinge ends from
    # being pushed through their limits (a numerical necessity here, sim/README.md).
    armature_kg_m2: float = 4e-5

    name = "revolve"
    unpowered_friction_nm = 0.0  # Revolve sets no joint friction (Gazebo's default 0)

    def drive(
        self,
        targets: Sequence[float | None],
        angles: Sequence[float],
        speeds: Sequence[float],
    ) -> tuple[list[float], list[float]]:
        """velocity = P (target - angle), clipped to the joint's velocity limit."""
        p, top, torque = self.p_gain, self.max_velocity_rad_s, self.max_torque_nm
        velocities: list[float] = []
        forces: list[float] = []
        for target, angle in zip(targets, angles, strict=True):
            if target is None:
                velocities.append(0.0)
                forces.append(0.0)
                continue
            velocity = p * (target - angle)
            velocities.append(-top if velocity < -top else (top if velocity > top else velocity))
            forces.append(torque)
        return velocities, forces


@dataclass(frozen=True)
class IdealServo:
    """PyBullet's POSITION_CONTROL as this twin first used it (Bullet applies it per sub-step)."""

    position_gain: float = 0.3  # kp in [0, 1]
    velocity_gain: float = 1.0  # kd in [0, 1]
    torque_nm: float = MG90S.torque_nm
    max_velocity_rad_s: float = MG90S.speed_rad_s
    limp_friction_nm: float = 0.02
    latency_ticks: int = 0
    armature_kg_m2: float = 0.0  # as the first twin had: older runs stay reproducible

    name = "ideal"

    @property
    def unpowered_friction_nm(self) -> float:
        """The friction motor of an unpowered hinge."""
        return self.limp_friction_nm


SERVO_MODELS: dict[str, ServoModel] = {
    "mg90s": MG90SServo(),
    "revolve": RevolveServo(),
    "ideal": IdealServo(),
}
DEFAULT_SERVO = "mg90s"


def servo_model(name: str) -> ServoModel:
    """The servo model of this name; ValueError listing the names otherwise."""
    try:
        return SERVO_MODELS[name]
    except KeyError:
        raise ValueError(f"servo model {name!r} is not one of {', '.join(SERVO_MODELS)}") from None


def substep_law(model: ServoModel) -> SubstepServo | None:
    """The model's per-sub-step law, or None for the ideal motor (PyBullet's own controller)."""
    if isinstance(model, MG90SServo | RevolveServo):
        return model
    return None
