"""Physics settings of the twin: time step, control rate, solver, friction and servo model.

Choices (see sim/README.md): a 0.004 s physics step (between the thesis' ODE 0.003 s and
RoboGen's 0.005 s; five steps per 50 Hz control tick, the firmware's rate); 50 solver
iterations (PyBullet's default: with 10-35, random bodies under step policies pushed hinges
20 degrees through their limits, and for spider9 the extra iterations cost under 20 %);
lateral friction 1.0 for printed PLA on carpet; the servos' model by name (sim.world.servo_models:
`mg90s` by default, `revolve`, `ideal`).
"""

from __future__ import annotations

from dataclasses import dataclass

from sim.world.servo_models import DEFAULT_SERVO, ServoModel, servo_model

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
    servo: str = DEFAULT_SERVO  # the active hinges' servo model (sim.world.servo_models)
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
        servo_model(self.servo)  # a known name

    @property
    def servo_model(self) -> ServoModel:
        """The servo model named by `servo`."""
        return servo_model(self.servo)

    @property
    def control_period_s(self) -> float:
        """Seconds per control tick."""
        return 1.0 / self.control_hz

    @property
    def steps_per_tick(self) -> int:
        """Physics steps per control tick."""
        return round(self.control_period_s / self.time_step_s)


DEFAULT_PHYSICS = PhysicsSettings()
