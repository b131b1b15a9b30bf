"""Where a firmware-in-the-loop control tick of the twin spends its time (spider9).

Run: .venv/bin/python bench/twin_profile.py [--seconds 30] [--wall] [--cprofile]
Plain runs without instrumentation give the per-tick totals (wall-clock and CPU time) of the
firmware and the direct paths, interleaved; `firmware - direct` is what the firmware and the
twin buses add. Then each stage of `FirmwareController.tick` and of the world step is wrapped
in a timer for one more run; the stage means are per control tick (a stage that runs every
other tick, like the tracker fix, is averaged over all ticks). Stages are timed in thread CPU
time (a shared machine's waits for a core are not counted), less the timer's own cost, or
with `--wall` by the wall clock. Nested stages are included in the totals around them. With
`--cprofile` the instrumented run is replaced by a cProfile run and its top functions.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pybullet as pb

from genome.formats import read_genome
from genome.genome import Genome
from sim.bench import BENCH_ROBOT
from sim.scenarios import Driven, add_driven, robot_config, run_world
from sim.twin.controllers import FirmwareController
from sim.world.scene import World


def _call_cost(clock: Callable[[], float], calls: int = 100_000) -> float:
    start = clock()
    for _ in range(calls):
        clock()
    return (clock() - start) / calls


class StageTimes:
    """Accumulated seconds per stage name, by a clock less its own cost per reading."""

    def __init__(self, clock: Callable[[], float] = time.thread_time) -> None:
        self.seconds: dict[str, float] = {}
        self.clock = clock
        self.overhead = _call_cost(clock)

    def wrap(self, owner: object, attribute: str, stage: str) -> None:
        """Replace `owner.attribute` (a bound method) by a timed call of it (if it has one)."""
        inner: Callable[..., Any] | None = getattr(owner, attribute, None)
        if inner is None:
            return
        seconds, clock, overhead = self.seconds, self.clock, self.overhead
        seconds.setdefault(stage, 0.0)

        def timed(*args: Any, **kwargs: Any) -> Any:
            start = clock()
            try:
                return inner(*args, **kwargs)
            finally:
                seconds[stage] += clock() - start - overhead

        object.__setattr__(owner, attribute, timed)  # frozen dataclasses too


def _world_and_robot(genome: Genome, firmware: bool) -> tuple[World, Driven]:
    config = robot_config(genome, BENCH_ROBOT, 1, algorithm="D", seed=1, evaluation_time_s=10.0)
    world = World()
    driven = add_driven(world, genome, BENCH_ROBOT, config, firmware, np.random.default_rng(1))
    return world, driven


def tick_us(genome: Genome, firmware: bool, seconds: float) -> tuple[float, float]:
    """Mean wall-clock and CPU microseconds per control tick (physics included), plain run."""
    world, driven = _world_and_robot(genome, firmware)
    with world:
        start, cpu = time.perf_counter(), time.thread_time()
        run_world(world, [driven], seconds)
        elapsed, cpu = time.perf_counter() - start, time.thread_time() - cpu
    ticks = seconds * world.settings.control_hz
    return 1e6 * elapsed / ticks, 1e6 * cpu / ticks


def instrument(controller: FirmwareController, world: World, times: StageTimes) -> None:
    """Wrap every stage of a firmware tick and of the world step."""
    twin = controller.twin
    robot, hardware = twin.robot, twin.hardware
    times.wrap(robot, "fix", "tracker fix (robot.fix)")
    times.wrap(controller.trail, "add", "tracker trail (Trail.add)")
    readout = "core_state" if hasattr(robot, "core_state") else "core_motion"  # older twins
    times.wrap(robot, readout, f"physics readout (robot.{readout})")
    times.wrap(robot, "light_sensor", "light sensor pose (robot.light_sensor)")
    times.wrap(twin.light, "level", "light model (LightModel.level)")
    times.wrap(twin.chips, "sense", "chips fed (TwinChips.sense)")
    times.wrap(hardware, "read_sensors", "sensor drivers (read_sensors)")
    times.wrap(twin.core, "tick", "core (RobotCore.tick)")
    times.wrap(hardware.servos, "command", "servo drivers (ServoBank.command)")
    times.wrap(hardware, "show", "status LED (hardware.show)")
    times.wrap(twin.chips, "servo_targets", "pulses decoded (servo_targets)")
    times.wrap(robot, "set_targets", "joint motors (robot.set_targets)")
    times.wrap(twin, "tick", "twin tick total (FirmwareTwin.tick)")
    times.wrap(controller, "tick", "controller tick total")
    client = world.client
    step = pb.stepSimulation
    seconds, clock, overhead = times.seconds, times.clock, times.overhead
    seconds["physics (stepSimulation)"] = 0.0

    def timed_step() -> None:
        start = clock()
        step(physicsClientId=client)
        seconds["physics (stepSimulation)"] += clock() - start - overhead

    world.step = _stepper(world, timed_step)  # type: ignore[method-assign]
    times.wrap(robot, "check", "blow-up check (robot.check)")


def _stepper(world: World, physics: Callable[[], None]) -> Callable[..., None]:
    def step(check: bool = True) -> None:
        physics()
        world.ticks += 1
        if check:
            t = world.time
            for robot in world.robots:
                robot.check(t)

    return step


def stage_breakdown(
    genome: Genome, seconds: float, clock: Callable[[], float] = time.thread_time
) -> tuple[dict[str, float], int]:
    """Microseconds per control tick of each stage (one instrumented firmware run)."""
    world, driven = _world_and_robot(genome, True)
    assert driven.firmware is not None
    times = StageTimes(clock)
    with world:
        instrument(driven.firmware, world, times)
        run_world(world, [driven], seconds)
        ticks = world.ticks
    return {stage: 1e6 * s / ticks for stage, s in times.seconds.items()}, ticks


def cprofile_run(genome: Genome, seconds: float, top: int = 40) -> str:
    """cProfile's top functions (by own time) of one firmware run."""
    world, driven = _world_and_robot(genome, True)
    profile = cProfile.Profile()
    with world:
        profile.enable()
        run_world(world, [driven], seconds)
        profile.disable()
    out = io.StringIO()
    pstats.Stats(profile, stream=out).sort_stats("tottime").print_stats(top)
    return out.getvalue()


def main() -> None:
    """Print the totals and the per-stage breakdown (or the cProfile table)."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=30.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=3, help="plain runs of each path")
    parser.add_argument("--wall", action="store_true", help="time stages by the wall clock")
    parser.add_argument("--cprofile", action="store_true")
    args = parser.parse_args()
    genome = read_genome(BENCH_ROBOT)
    runs: dict[str, list[tuple[float, float]]] = {"direct": [], "firmware": []}
    for _ in range(args.repeats):  # interleaved: the machine's load drifts
        runs["direct"].append(tick_us(genome, False, args.seconds))
        runs["firmware"].append(tick_us(genome, True, args.seconds))
    print(f"{BENCH_ROBOT}: us per control tick, median of {args.repeats} plain runs (wall, CPU)")
    medians = {}
    for path, figures in runs.items():
        wall, cpu = (float(np.median([f[k] for f in figures])) for k in (0, 1))
        medians[path] = (wall, cpu)
        listed = " ".join(f"{w:.0f}/{c:.0f}" for w, c in figures)
        print(f"  {path:8s} wall {wall:6.1f}  CPU {cpu:6.1f}   runs {listed}")
    (dw, dc), (fw, fc) = medians["direct"], medians["firmware"]
    print(f"  firmware - direct: wall {fw - dw:.1f}, CPU {fc - dc:.1f}")
    print(f"  rtf_firmware / rtf_direct: wall {dw / fw:.3f}, CPU {dc / fc:.3f}")
    if args.cprofile:
        print(cprofile_run(genome, args.seconds))
        return
    clock = time.perf_counter if args.wall else time.thread_time
    stages, ticks = stage_breakdown(genome, args.seconds, clock)
    kind = "wall-clock" if args.wall else "CPU"
    print(f"stages, {kind} us per control tick ({ticks} ticks, instrumented run):")
    for stage, us in stages.items():
        print(f"  {stage:42s} {us:7.1f}")


if __name__ == "__main__":
    main()
