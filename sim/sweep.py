"""The stability sweep: zoo robots and random valid bodies under random policies must not blow up.

A random policy sets every servo to a new uniform target in its range every 0.25 s (steps,
the hardest thing a brain can ask of the physics: full-torque moves at full speed). Each
body gets its own world and its own seed; a blow-up is reported with the body's seed, the
robot's name, the time and what went wrong.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass

import numpy as np

from genome import zoo
from genome.genome import Genome
from genome.variation import random_genome
from sim.physics import DEFAULT_PHYSICS, PhysicsSettings
from sim.stability import SimulationError
from sim.world import World

RANDOM_TARGET_PERIOD_S = 0.25


@dataclass(frozen=True)
class BodyOutcome:
    """One body's stability run."""

    name: str
    seed: int | None
    parts: int
    hinges: int
    seconds: float
    problem: str | None  # None: it stayed sane


@dataclass(frozen=True)
class SweepReport:
    """Everything the sweep found."""

    bodies: int
    failures: tuple[BodyOutcome, ...]
    simulated_s: float
    wall_s: float

    def to_json(self) -> dict[str, object]:
        """The report as a JSON object."""
        return {
            "bodies": self.bodies,
            "failures": [asdict(f) for f in self.failures],
            "simulated_s": round(self.simulated_s, 1),
            "wall_s": round(self.wall_s, 1),
        }


def random_policy_run(
    genome: Genome,
    name: str,
    seconds: float,
    seed: int,
    settings: PhysicsSettings = DEFAULT_PHYSICS,
) -> str | None:
    """Run one body under a random policy; the blow-up's message, or None."""
    rng = np.random.default_rng(seed)
    with World(settings=settings) as world:
        robot = world.add_robot(genome.body, name)
        servo = [robot.all_joints.index(j) for j in robot.active_joints]
        limits = np.array([robot.joint_limits[k] for k in servo]).reshape(-1, 2)
        every = max(1, round(RANDOM_TARGET_PERIOD_S * settings.control_hz))
        try:
            for tick in range(round(seconds * settings.control_hz)):
                if robot.hinge_count and tick % every == 0:
                    targets = rng.uniform(limits[:, 0], limits[:, 1])
                    robot.set_targets(targets.tolist())
                world.step()
        except SimulationError as error:
            return str(error)
    return None


def _outcome(job: tuple[str, int | None, float]) -> BodyOutcome:
    name, seed, seconds = job
    genome = zoo.load(name) if seed is None else random_genome(seed, name=name)
    problem = random_policy_run(genome, name, seconds, 0 if seed is None else seed)
    body = genome.body
    return BodyOutcome(name, seed, len(body), len(body.active_hinges()), seconds, problem)


def sweep_jobs(
    bodies: int, seconds: float, first_seed: int, with_zoo: bool
) -> list[tuple[str, int | None, float]]:
    """What to run: the zoo robots (seed None), then `bodies` random bodies."""
    jobs: list[tuple[str, int | None, float]] = []
    if with_zoo:
        jobs += [(name, None, seconds) for name in zoo.names()]
    jobs += [(f"random-{s}", s, seconds) for s in range(first_seed, first_seed + bodies)]
    return jobs


def stability_sweep(
    bodies: int,
    seconds: float = 30.0,
    first_seed: int = 0,
    with_zoo: bool = True,
    workers: int = 1,
) -> SweepReport:
    """Run the sweep (in `workers` processes); failures are collected, not raised."""
    jobs = sweep_jobs(bodies, seconds, first_seed, with_zoo)
    start = time.perf_counter()
    outcomes: Iterable[BodyOutcome]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            outcomes = list(pool.map(_outcome, jobs, chunksize=4))
    else:
        outcomes = [_outcome(job) for job in jobs]
    failures = tuple(o for o in outcomes if o.problem is not None)
    wall = time.perf_counter() - start
    return SweepReport(len(jobs), failures, seconds * len(jobs), wall)
