"""Physics settings of the twin: time step, control rate, solver, friction and servo gains.

Choices (see sim/README.md): a 0.004 s physics step (between the thesis' ODE 0.003 s and
RoboGen's 0.005 s; five steps per 50 Hz control tick, the firmware's rate); 50 solver
iterations (PyBullet's default: with 10-35, random bodies under step policies pushed hinges
20 degrees through their limits, and for spider9 the extra iterations cost under 20 %);
lateral friction 1.0 for printed PLA on carpet; servos under POSITION_CONTROL with the
catalogue's torque as force and its speed as maxVelocity.
"""

from __future__ import annotations

from dataclasses import dataclass

STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class PhysicsSettings:
    """Everything that fixes how a world integrates (same settings, same seed: same run)."""

    time_step_s: float = 0.004
    control_hz: float = 50.0
    solver_iterations: int = 50
    gravity_m_s2: float = STANDARD_GRAVITY
    lateral_friction: float = 1.0  # PLA on carpet-like floor (Bullet multiplies both sides')
    spinning_friction: float = 0.0
    rolling_friction: float = 0.0
    restitution: float = 0.0
    position_gain: float = 0.3  # POSITION_CONTROL kp in [0, 1]
    velocity_gain: float = 1.0  # POSITION_CONTROL kd in [0, 1]
    limp_friction_nm: float = 0.02  # an unpowered MG90S's geared back-drive friction
    passive_friction_nm: float = 0.002  # a passive hinge's pin
    passive_damping: float = 0.001  # N m s/rad, a passive hinge's joint damping
    self_collision: bool = True  # between links that are not parent and child

    def __post_init__(self) -> None:
        if not self.time_step_s > 0.0:
            raise ValueError(f"time_step_s must be > 0, got {self.time_step_s}")
        if not self.control_hz > 0.0:
            raise ValueError(f"control_hz must be > 0, got {self.control_hz}")
        steps = self.control_period_s / self.time_step_s
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ValueError(
                f"the control period {self.control_period_s} s is not a whole number of "
                f"{self.time_step_s} s steps"
            )
        if self.solver_iterations < 1:
            raise ValueError(f"solver_iterations must be >= 1, got {self.solver_iterations}")
        for name in ("position_gain", "velocity_gain"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be in [0, 1] (PyBullet's gains), got {value}")

    @property
    def control_period_s(self) -> float:
        """Seconds per control tick."""
        return 1.0 / self.control_hz

    @property
    def steps_per_tick(self) -> int:
        """Physics steps per control tick."""
        return round(self.control_period_s / self.time_step_s)


DEFAULT_PHYSICS = PhysicsSettings()
