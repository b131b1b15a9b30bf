"""Real-time factors of the twin: firmware in the loop, brain direct, 30 robots in one world.

Each figure is simulated seconds per wall-clock second on this process's one core; the
robots learn (RL PoWER D, 10 s windows) so the learner's updates are in the loop too. The
`_cpu` figures divide by the thread's CPU time instead: on a machine shared with other
work the wall clock also counts the time the process waited for a core, the CPU time not.
The single-robot runs are repeated, direct and firmware in turn (SINGLE_REPEATS pairs): the
real-time factors are the medians of the runs, the cost ratios the medians of the pairs'
ratios (a pair runs close together in time, so load drifts cancel).
Memory per robot is the growth of this process's resident set while the 30-robot world was
built and run, divided by 30.
"""

from __future__ import annotations

import resource
import time
from dataclasses import asdict, dataclass

import numpy as np

from genome.formats import read_genome
from genome.genome import Genome
from sim.scenarios import add_driven, robot_config, run_world
from sim.world.physics import DEFAULT_PHYSICS, PhysicsSettings
from sim.world.scene import World

BENCH_ROBOT = "spider9"
SINGLE_REPEATS = 3
GRID_SPACING_M = 0.6


@dataclass(frozen=True)
class BenchResult:
    """The measured figures (`python -m sim bench --json` prints these as its last line)."""

    robot: str
    servo: str
    time_step_s: float
    control_hz: float
    solver_iterations: int
    rtf_firmware: float
    rtf_direct: float
    firmware_cost_ratio: float  # rtf_firmware / rtf_direct (median over the pairs)
    rtf_30_robots: float
    memory_per_robot_mb: float
    rtf_firmware_cpu: float
    rtf_direct_cpu: float
    cost_ratio_cpu: float  # rtf_firmware_cpu / rtf_direct_cpu (median over the pairs)

    def to_json(self) -> dict[str, object]:
        """The result as a JSON object."""
        return asdict(self)


def _rss_mb() -> float:
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def single_rtf(
    genome: Genome, firmware: bool, seconds: float, settings: PhysicsSettings = DEFAULT_PHYSICS
) -> tuple[float, float]:
    """Simulated over wall-clock and over CPU seconds for one robot (firmware or direct)."""
    config = robot_config(genome, BENCH_ROBOT, 1, algorithm="D", seed=1, evaluation_time_s=10.0)
    with World(settings=settings) as world:
        driven = add_driven(world, genome, BENCH_ROBOT, config, firmware, np.random.default_rng(1))
        start, cpu = time.perf_counter(), time.thread_time()
        run_world(world, [driven], seconds)
        wall, cpu = time.perf_counter() - start, time.thread_time() - cpu
        return seconds / wall, seconds / max(cpu, 1e-9)


def crowd_rtf(
    genome: Genome, robots: int, seconds: float, settings: PhysicsSettings = DEFAULT_PHYSICS
) -> tuple[float, float]:
    """Real-time factor and memory per robot (MB) of `robots` robots with firmware in one world."""
    before = _rss_mb()
    columns = int(np.ceil(np.sqrt(robots)))
    with World(settings=settings) as world:
        driven = []
        for i in range(robots):
            name = f"{BENCH_ROBOT}-{i}"
            config = robot_config(genome, name, i, algorithm="D", seed=i, evaluation_time_s=10.0)
            position = (GRID_SPACING_M * (i % columns), GRID_SPACING_M * (i // columns))
            rng = np.random.default_rng(i)
            driven.append(add_driven(world, genome, name, config, True, rng, position, 0.0))
        start = time.perf_counter()
        run_world(world, driven, seconds)
        rtf = seconds / (time.perf_counter() - start)
        memory = (_rss_mb() - before) / robots
    return rtf, memory


def run_bench(
    seconds: float = 30.0,
    crowd_seconds: float = 10.0,
    settings: PhysicsSettings = DEFAULT_PHYSICS,
    repeats: int = SINGLE_REPEATS,
) -> BenchResult:
    """All figures for spider9."""
    if repeats < 1:
        raise ValueError(f"run_bench: repeats must be >= 1, got {repeats}")
    genome = read_genome(BENCH_ROBOT)
    pairs = []
    for _ in range(repeats):
        direct = single_rtf(genome, False, seconds, settings)
        firmware = single_rtf(genome, True, seconds, settings)
        pairs.append((direct, firmware))

    def median(values: list[float]) -> float:
        return float(np.median(values))

    wall = [(d[0], f[0]) for d, f in pairs]
    cpu = [(d[1], f[1]) for d, f in pairs]
    crowd, memory = crowd_rtf(genome, 30, crowd_seconds, settings)
    return BenchResult(
        BENCH_ROBOT,
        settings.servo,
        settings.time_step_s,
        settings.control_hz,
        settings.solver_iterations,
        round(median([f for _, f in wall]), 2),
        round(median([d for d, _ in wall]), 2),
        round(median([f / d for d, f in wall]), 3),
        round(crowd, 3),
        round(memory, 2),
        round(median([f for _, f in cpu]), 2),
        round(median([d for d, _ in cpu]), 2),
        round(median([f / d for d, f in cpu]), 3),
    )
