"""Isolated trials of a brain on a body in the twin, and the HyperNEAT lifetime-learning loop.

The CPG studies (thesis ch. 6-10) evaluate controllers one at a time from a fixed start: every
trial builds a fresh plane world (~20 ms), drops the body at the origin heading +x, lets it
settle with all hinges at 0, then plays the brain for the evaluation time through the direct
path (brain targets straight onto the joints, the same brains the firmware runs) on the
settings' servo model (`TrialSettings.physics.servo`; every study names its scale's). The core's
floor position is sampled every `sample_every_ticks` control ticks (10 Hz at 50 Hz), which is
what the fitness functions read, and the plausibility monitor (sim.twin.plausibility) samples every
control tick of the evaluation (not of the settle). A fresh world per trial makes a trial a pure
function of (body, brain, settings): the order in which a study evaluates pairs cannot change
results.

`learn_cpg` is the lifetime learner of ch. 8-10: HyperNEAT proposes CPPNs, each is decoded into
the body's CPG (`cpg_from_cppn`) and scored by a fitness function of the trajectory.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

from arena.server.trails import directed_fitness
from firmware.brains.base import NO_SENSORS, Brain
from firmware.brains.cpg import CPGBrain
from firmware.brains.cppn import CPPN, cpg_from_cppn
from firmware.learning.fitness import ONLINE_LOCOMOTION
from firmware.learning.hyperneat import HyperNEAT
from genome.body import Body
from sim.twin.plausibility import Plausibility
from sim.world.physics import DEFAULT_PHYSICS, PhysicsSettings
from sim.world.scene import World
from sim.world.servo_models import servo_model
from sim.world.stability import SimulationError

SAMPLE_EVERY_TICKS = 5
# The record fields of the plausibility figures (sim.twin.plausibility).
PLAUSIBILITY_KEYS: tuple[str, ...] = tuple(f.name for f in fields(Plausibility))


def plausibility_fields(figures: Plausibility | None) -> dict[str, float | None]:
    """The four record fields of a trial's plausibility figures (None each when unknown)."""
    if figures is None:
        return dict.fromkeys(PLAUSIBILITY_KEYS)
    return dict(figures.to_json())


def servo_summary(name: str) -> str:
    """`name`: the first line of its model's description, without its full stop (for reports)."""
    doc = (type(servo_model(name)).__doc__ or "").strip().splitlines()
    return f"`{name}`: {doc[0].rstrip('.')}" if doc else f"`{name}`"


@dataclass(frozen=True)
class TrialSettings:
    """How long a trial settles and runs, and how often the core's position is sampled."""

    evaluation_s: float
    settle_s: float = 1.0
    sample_every_ticks: int = SAMPLE_EVERY_TICKS
    physics: PhysicsSettings = DEFAULT_PHYSICS

    @classmethod
    def on(cls, servo: str, evaluation_s: float, settle_s: float = 1.0) -> TrialSettings:
        """Trials on the servo model `servo` (sim.world.servo_models), default physics otherwise."""
        return cls(evaluation_s, settle_s, physics=PhysicsSettings(servo=servo))

    def __post_init__(self) -> None:
        if not self.evaluation_s > 0.0:
            raise ValueError(f"trial evaluation_s must be > 0, got {self.evaluation_s}")
        if self.settle_s < 0.0:
            raise ValueError(f"trial settle_s must be >= 0, got {self.settle_s}")
        if self.sample_every_ticks < 1:
            every = self.sample_every_ticks
            raise ValueError(f"trial sample_every_ticks must be >= 1, got {every}")


@dataclass(frozen=True)
class Trajectory:
    """The core's floor positions during a trial (time from the end of settling), or why not.

    `plausibility`: the figures of the evaluation's control ticks (up to a physics failure);
    None when no evaluation tick ran or the body has no joints.
    """

    times: tuple[float, ...]
    points: tuple[tuple[float, float], ...]
    error: str | None = None
    plausibility: Plausibility | None = None

    def plausibility_fields(self) -> dict[str, float | None]:
        """The four plausibility record fields (None each when unknown)."""
        return plausibility_fields(self.plausibility)

    @property
    def ok(self) -> bool:
        """The trial ran to the end without a physics failure."""
        return self.error is None and len(self.points) >= 2

    @property
    def duration_s(self) -> float:
        """Time between the first and the last sample."""
        return self.times[-1] - self.times[0] if len(self.times) >= 2 else 0.0

    @property
    def path_m(self) -> float:
        """Length of the sampled path."""
        return sum(math.dist(a, b) for a, b in zip(self.points, self.points[1:], strict=False))

    @property
    def displacement(self) -> tuple[float, float]:
        """End minus start."""
        if len(self.points) < 2:
            return (0.0, 0.0)
        (x0, y0), (x1, y1) = self.points[0], self.points[-1]
        return (x1 - x0, y1 - y0)

    @property
    def distance_m(self) -> float:
        """Straight-line distance from start to end."""
        return math.hypot(*self.displacement)

    @property
    def speed_m_s(self) -> float:
        """Straight-line speed over the trial."""
        return self.distance_m / self.duration_s if self.duration_s > 0.0 else 0.0

    def to_json(self, every: int = 1) -> dict[str, Any]:
        """Every `every`-th sample (and the last), rounded to 0.1 mm, for records and plots."""
        keep = list(range(0, len(self.points), every))
        if self.points and keep[-1] != len(self.points) - 1:
            keep.append(len(self.points) - 1)
        return {
            "t": [round(self.times[i], 3) for i in keep],
            "xy": [[round(self.points[i][0], 4), round(self.points[i][1], 4)] for i in keep],
            "error": self.error,
        }


def run_trial(body: Body, brain: Brain, settings: TrialSettings) -> Trajectory:
    """Play `brain` on `body` from rest at the origin (heading +x); the sampled trajectory."""
    physics = settings.physics
    period = physics.control_period_s
    times: list[float] = []
    points: list[tuple[float, float]] = []
    with World(settings=physics) as world:
        robot = world.add_robot(body, "trial", position=(0.0, 0.0), heading=0.0)
        if brain.hinge_count != robot.hinge_count:
            raise ValueError(
                f"trial: the brain drives {brain.hinge_count} hinges, the body has "
                f"{robot.hinge_count}"
            )
        rest = [0.0] * robot.hinge_count
        # No figures for a body without joints (SimRobot.joint_angles cannot read none).
        monitor = world.plausibility_monitor(robot) if robot.all_joints else None
        sampled = 0  # evaluation ticks the monitor saw
        try:
            for _ in range(round(settings.settle_s * physics.control_hz)):
                robot.set_targets(rest)
                world.step()
            start = world.time
            ticks = round(settings.evaluation_s * physics.control_hz)
            for tick in range(ticks + 1):
                if tick % settings.sample_every_ticks == 0 or tick == ticks:
                    position, _ = robot.core_frame()
                    times.append(world.time - start)
                    points.append((float(position[0]), float(position[1])))
                if tick == ticks:
                    break
                robot.set_targets(brain.step(world.time, period, NO_SENSORS).tolist())
                world.step()
                if monitor is not None:
                    monitor.sample()
                    sampled += 1
        except SimulationError as failure:
            figures = monitor.take() if monitor is not None and sampled else None
            return Trajectory(tuple(times), tuple(points), str(failure), figures)
        figures = monitor.take() if monitor is not None and sampled else None
    return Trajectory(tuple(times), tuple(points), plausibility=figures)


def cpg_trial(body: Body, cppn: CPPN, settings: TrialSettings) -> Trajectory:
    """A trial of the CPG a CPPN writes for this body."""
    return run_trial(body, CPGBrain(cpg_from_cppn(cppn, body)), settings)


# Fitness functions of a trajectory; None marks an invalid trial (dropped by the learners).
Fitness = Callable[[Trajectory], float | None]


def speed_fitness(trajectory: Trajectory) -> float | None:
    """Straight-line speed (m/s): the locomotion fitness of the ch. 8-10 learning."""
    return trajectory.speed_m_s if trajectory.ok else None


def online_fitness(trajectory: Trajectory) -> float | None:
    """Eq. 3.1: f = v + 5 s over the whole trial."""
    if not trajectory.ok:
        return None
    return ONLINE_LOCOMOTION.score(trajectory.path_m, trajectory.distance_m)


def directed(target_rad: float) -> Fitness:
    """Eq. 6.1-6.5 towards `target_rad` (CCW from the start heading)."""

    def fitness(trajectory: Trajectory) -> float | None:
        if not trajectory.ok:
            return None
        start, end = trajectory.points[0], trajectory.points[-1]
        return directed_fitness(start, end, trajectory.path_m, target_rad).fitness

    return fitness


@dataclass
class LearningRun:
    """What `learn_cpg` did: the learner afterwards and one record per evaluation."""

    learner: HyperNEAT
    records: list[dict[str, Any]] = field(default_factory=list)
    best_fitness: float = -math.inf
    best_cppn: dict[str, Any] | None = None
    best_trajectory: Trajectory | None = None
    invalid: int = 0


def learn_cpg(
    body: Body,
    learner: HyperNEAT,
    evaluations: int,
    fitness: Fitness,
    settings: TrialSettings,
    invalid_fitness: float = 0.0,
) -> LearningRun:
    """Run `evaluations` HyperNEAT evaluations of CPPN -> CPG brains on `body`.

    A trial whose physics fails (or whose fitness is not finite) is told `invalid_fitness`
    (default 0: it scores like standing still, for speed, eq. 3.1 and eq. 6.5 alike), marked
    `invalid` in its record and counted; trials are deterministic, so asking again would only
    repeat the failure. Each record carries the trial's plausibility figures (PLAUSIBILITY_KEYS).
    """
    run = LearningRun(learner)
    for index in range(1, evaluations + 1):
        genome = learner.ask()
        trajectory = cpg_trial(body, CPPN.from_json(genome), settings)
        value = fitness(trajectory)
        invalid = value is None or not math.isfinite(value)
        score = invalid_fitness if invalid or value is None else value
        if invalid:
            run.invalid += 1
        generation = learner.generation
        learner.tell(score)
        if score > run.best_fitness:
            run.best_fitness, run.best_cppn, run.best_trajectory = score, genome, trajectory
        run.records.append(
            {
                "evaluation": index,
                "generation": generation,
                "fitness": score,
                "best_fitness": run.best_fitness,
                "speed_m_s": trajectory.speed_m_s,
                "invalid": invalid,
                **trajectory.plausibility_fields(),
            }
        )
    return run
