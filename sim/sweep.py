"""The stability sweep: zoo robots and random valid bodies under random policies must not blow up.

A random policy sets every servo to a new uniform target in its range every 0.25 s (steps,
the hardest thing a brain can ask of the physics: full-torque moves at full speed). Each
body gets its own world and its own seed; a blow-up is reported with the body's seed, the
robot's name, the time and what went wrong. Every tick also measures how far any hinge went
past its limit: a body whose worst overshoot exceeds OVERSHOOT_LIMIT_DEG is counted (target:
at most 1 % of random bodies; the cause and the fix are in sim/README.md).
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass

import numpy as np

from genome import zoo
from genome.formats import read_zoo
from genome.genome import Genome
from genome.variation import random_genome
from sim.world.physics import DEFAULT_PHYSICS, PhysicsSettings
from sim.world.scene import World
from sim.world.stability import SimulationError

RANDOM_TARGET_PERIOD_S = 0.25
OVERSHOOT_LIMIT_DEG = 5.0
OVERSHOOT_TARGET = 0.01  # of the random bodies


@dataclass(frozen=True)
class BodyOutcome:
    """One body's stability run."""

    name: str
    seed: int | None
    parts: int
    hinges: int
    seconds: float
    problem: str | None  # None: it stayed sane
    max_overshoot_deg: float = 0.0  # the farthest any hinge went past its limit


@dataclass(frozen=True)
class SweepReport:
    """Everything the sweep found."""

    bodies: int
    failures: tuple[BodyOutcome, ...]
    simulated_s: float
    wall_s: float
    servo: str = DEFAULT_PHYSICS.servo
    overshooting: tuple[BodyOutcome, ...] = ()  # past OVERSHOOT_LIMIT_DEG (random bodies)
    random_bodies: int = 0

    @property
    def overshoot_fraction(self) -> float:
        """Share of the random bodies with a hinge more than OVERSHOOT_LIMIT_DEG past a limit."""
        return len(self.overshooting) / self.random_bodies if self.random_bodies else 0.0

    def to_json(self) -> dict[str, object]:
        """The report as a JSON object."""
        return {
            "bodies": self.bodies,
            "servo": self.servo,
            "failures": [asdict(f) for f in self.failures],
            "random_bodies": self.random_bodies,
            "overshoot_limit_deg": OVERSHOOT_LIMIT_DEG,
            "overshooting": [asdict(o) for o in self.overshooting],
            "overshoot_fraction": round(self.overshoot_fraction, 4),
            "simulated_s": round(self.simulated_s, 1),
            "wall_s": round(self.wall_s, 1),
        }


def random_policy_run(
    genome: Genome,
    name: str,
    seconds: float,
    seed: int,
    settings: PhysicsSettings = DEFAULT_PHYSICS,
) -> tuple[str | None, float]:
    """Run one body under a random policy; the blow-up's message (or None) and the worst
    overshoot past a hinge limit (degrees)."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    with World(settings=settings) as world:
        robot = world.add_robot(genome.body, name)
        servo = [robot.all_joints.index(j) for j in robot.active_joints]
        limits = np.array([robot.joint_limits[k] for k in servo]).reshape(-1, 2)
        every = max(1, round(RANDOM_TARGET_PERIOD_S * settings.control_hz))
        monitor = world.plausibility_monitor(robot)
        try:
            for tick in range(round(seconds * settings.control_hz)):
                if robot.hinge_count and tick % every == 0:
                    targets = rng.uniform(limits[:, 0], limits[:, 1])
                    robot.set_targets(targets.tolist())
                world.step()
                monitor.sample()
        except SimulationError as error:
            return str(error), max(worst, monitor.take().max_overshoot_deg)
    return None, monitor.take().max_overshoot_deg


def _outcome(job: tuple[str, int | None, float, PhysicsSettings]) -> BodyOutcome:
    name, seed, seconds, settings = job
    genome = read_zoo(name) if seed is None else random_genome(seed, name=name)
    problem, overshoot = random_policy_run(
        genome, name, seconds, 0 if seed is None else seed, settings
    )
    body = genome.body
    return BodyOutcome(
        name, seed, len(body), len(body.active_hinges()), seconds, problem, round(overshoot, 2)
    )


def sweep_jobs(
    bodies: int,
    seconds: float,
    first_seed: int,
    with_zoo: bool,
    settings: PhysicsSettings = DEFAULT_PHYSICS,
) -> list[tuple[str, int | None, float, PhysicsSettings]]:
    """What to run: the zoo robots (seed None), then `bodies` random bodies."""
    jobs: list[tuple[str, int | None, float, PhysicsSettings]] = []
    if with_zoo:
        jobs += [(name, None, seconds, settings) for name in zoo.names()]
    jobs += [(f"random-{s}", s, seconds, settings) for s in range(first_seed, first_seed + bodies)]
    return jobs


def stability_sweep(
    bodies: int,
    seconds: float = 30.0,
    first_seed: int = 0,
    with_zoo: bool = True,
    workers: int = 1,
    settings: PhysicsSettings = DEFAULT_PHYSICS,
) -> SweepReport:
    """Run the sweep (in `workers` processes); failures are collected, not raised."""
    jobs = sweep_jobs(bodies, seconds, first_seed, with_zoo, settings)
    start = time.perf_counter()
    outcomes: Iterable[BodyOutcome]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            outcomes = list(pool.map(_outcome, jobs, chunksize=4))
    else:
        outcomes = [_outcome(job) for job in jobs]
    outcomes = list(outcomes)
    failures = tuple(o for o in outcomes if o.problem is not None)
    randoms = [o for o in outcomes if o.seed is not None]
    over = tuple(o for o in randoms if o.max_overshoot_deg > OVERSHOOT_LIMIT_DEG)
    wall = time.perf_counter() - start
    return SweepReport(
        len(jobs), failures, seconds * len(jobs), wall, settings.servo, over, len(randoms)
    )
