"""Study `rlpower` (thesis ch. 4): RL PoWER variants A-D on the 12-robot suite, online.

One task = one robot, one algorithm, one run: the robot learns in a plane world without
reset (each evaluation starts where the last one ended, as in the thesis's Gazebo runs).
The twin's direct-brain path drives the joints (the same `RLPower` learner and spline brain
the firmware runs, ~1.7x faster than the firmware in the loop) on the scale's servo model and
gait period; the reward is eq. 4.2 from the core's displacement over the evaluation. Runs of
one robot share a seed across the four algorithms (common random numbers: the same initial
policy and noise stream).

Per evaluation the task records the speed, the best speed so far, the spline size, the step
size, the plausibility figures (sim.twin.plausibility) and the control-point diversity M_t of the
ranked policies (eq. 4.6-4.8: population standard deviation of each control point over the k
ranked policies, averaged over points).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from firmware.brains.spline import SplineBrain, SplinePolicy
from firmware.learning.fitness import rlpower_reward
from firmware.learning.rlpower import VARIANTS, RLPower, RLPowerConfig
from genome.formats import read_genome
from genome.zoo import CH4_SUITE
from sim.study.config import ScaleTable, StudyConfigError, task_seed
from sim.study.tasks import Task, TaskResult
from sim.world.physics import PhysicsSettings
from sim.world.scene import World
from sim.world.stability import SimulationError

ZOO_SUITE = CH4_SUITE
KEYS = (
    "robots",
    "gait_period_s",
    "algorithms",
    "runs",
    "evaluations",
    "evaluation_s",
    "settle_s",
    "seed",
    "epochs",
    "correction",
    "rlpower",
)
FIXED_RLPOWER = ("variant", "max_evaluations", "period_s")


def parse_params(table: ScaleTable) -> dict[str, Any]:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    overrides = table.get("rlpower", dict, {"initial_size": 2})
    for key in FIXED_RLPOWER:
        if key in overrides:
            where = f"{table.where}.rlpower.{key}"
            if key == "period_s":
                raise StudyConfigError(f"{where}: the gait period is the scale's gait_period_s")
            raise StudyConfigError(f"{where}: set by the study, not the file")
    evaluations = table.count("evaluations")
    try:
        RLPowerConfig.from_json({**overrides, "max_evaluations": evaluations})
    except ValueError as error:
        raise StudyConfigError(f"{table.where}.rlpower: {error}") from None
    params: dict[str, Any] = {
        "robots": list(table.strings("robots", ZOO_SUITE)),
        "servo": table.servo(),
        "gait_period_s": table.positive("gait_period_s"),
        "algorithms": list(table.strings("algorithms", VARIANTS)),
        "runs": table.count("runs"),
        "evaluations": evaluations,
        "evaluation_s": table.positive("evaluation_s"),
        "settle_s": float(table.get("settle_s", (int, float), 1.0)),
        "seed": int(table.get("seed", int)),
        "epochs": table.count("epochs", 10),
        "correction": str(table.get("correction", str, "bonferroni")),
        "rlpower": dict(overrides),
    }
    if params["correction"] not in ("bonferroni", "holm", "none"):
        raise StudyConfigError(f"{table.where}.correction: bonferroni, holm or none")
    return params


def task_id(robot: str, algorithm: str, run: int) -> str:
    """`spider9/A/run0`."""
    return f"{robot}/{algorithm}/run{run}"


def make_tasks(params: dict[str, Any]) -> list[Task]:
    """Every robot x algorithm x run (run-major, so partial results cover every robot)."""
    tasks = []
    for run in range(params["runs"]):
        for robot in params["robots"]:
            seed = task_seed(params["seed"], f"{robot}/run{run}")
            for algorithm in params["algorithms"]:
                task_params = {**params, "robot": robot, "algorithm": algorithm, "run": run}
                tasks.append(Task("rlpower", task_id(robot, algorithm, run), seed, task_params))
    return tasks


def control_point_diversity(learner: RLPower) -> float:
    """M_t: mean over control points of their population std over the ranked policies."""
    ranking = learner.ranking
    if len(ranking) < 2:
        return 0.0
    stacked = np.stack([p.policy.points for p in ranking])
    return float(np.mean(np.std(stacked, axis=0)))


def run_task(task: Task) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """One online learning run; (summary, per-evaluation records)."""
    p = task.params
    genome = read_genome(p["robot"])
    hinges = len(genome.body.active_hinges())
    config = RLPowerConfig.from_json(
        {
            **p["rlpower"],
            "variant": p["algorithm"],
            "max_evaluations": p["evaluations"],
            "period_s": p["gait_period_s"],
        }
    )
    learner = RLPower(hinges, task.seed, config)
    settings = PhysicsSettings(servo=p["servo"])
    period = settings.control_period_s
    ticks = round(p["evaluation_s"] * settings.control_hz)
    duration = ticks * period
    records: list[dict[str, Any]] = []
    best = 0.0
    error = None
    with World(settings=settings) as world:
        robot = world.add_robot(genome.body, p["robot"])
        monitor = world.plausibility_monitor(robot)
        try:
            for _ in range(round(p["settle_s"] * settings.control_hz)):
                robot.set_targets([0.0] * hinges)
                world.step()
            for index in range(1, p["evaluations"] + 1):
                brain = SplineBrain(SplinePolicy.from_json(learner.ask()))
                start, _ = robot.core_frame()
                monitor.take()  # from here: this evaluation's figures
                for _ in range(ticks):
                    robot.set_targets(brain.step(world.time, period).tolist())
                    world.step()
                    monitor.sample()
                end, _ = robot.core_frame()
                dx, dy = float(end[0] - start[0]), float(end[1] - start[1])
                speed = 100.0 * math.hypot(dx, dy) / duration
                best = max(best, speed)
                size = learner.policy.size
                sigma = learner.sigma
                learner.tell(rlpower_reward(dx, dy, duration))
                records.append(
                    {
                        "evaluation": index,
                        "speed_cm_s": speed,
                        "best_cm_s": best,
                        "spline_size": size,
                        "sigma": sigma,
                        "diversity": control_point_diversity(learner),
                        **monitor.take().to_json(),
                    }
                )
        except SimulationError as failure:
            error = str(failure)
    reached = next((r["evaluation"] for r in records if r["best_cm_s"] >= best), 0)
    summary = {
        "robot": p["robot"],
        "algorithm": p["algorithm"],
        "run": p["run"],
        "evaluations": len(records),
        "best_cm_s": best,
        "evaluations_to_max": reached,
        "error": error,
    }
    return summary, records


def write_report(
    params: dict[str, Any], results: dict[str, TaskResult], out: Path, command: str
) -> Path:
    """Tables and figures (see rlpower_report)."""
    from sim.study.rlpower_report import write_rlpower_report

    return write_rlpower_report(params, results, out, command)
