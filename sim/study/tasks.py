"""Tasks: pure functions of (study, parameters, seed, task id), runnable in any process."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from sim.study.config import task_seed

V = TypeVar("V")


@dataclass(frozen=True)
class Task:
    """One unit of work; `params` is the JSON the study needs (the same on every backend)."""

    study: str
    task_id: str
    seed: int
    params: dict[str, Any]


@dataclass(frozen=True)
class TaskResult:
    """A task's summary row and its per-evaluation records (JSON), plus its wall-clock time and
    the CPU time of the process that ran it (None in stores made before it was recorded)."""

    task_id: str
    summary: dict[str, Any]
    records: list[dict[str, Any]]
    wall_s: float
    cpu_s: float | None = None


def compute_text(results: Mapping[str, TaskResult]) -> str:
    """The tasks' summed wall-clock time, and CPU time when every task has it (for reports)."""
    count = max(len(results), 1)
    wall = sum(r.wall_s for r in results.values())
    text = f"{wall / 3600:.2f} h of task time ({wall / count:.0f} s per task)"
    cpu = [r.cpu_s for r in results.values()]
    if results and all(c is not None for c in cpu):
        total = sum(c for c in cpu if c is not None)
        text += f", {total / 3600:.2f} h of CPU time ({total / count:.0f} s per task)"
    return text


class RobotRuns(Protocol):
    """Parameters of a study whose tasks are robot x variant x run."""

    @property
    def robots(self) -> tuple[str, ...]: ...

    @property
    def runs(self) -> int: ...

    @property
    def seed(self) -> int: ...


class TaskJson(Protocol):
    """A task's inputs (a study's task dataclass): its JSON."""

    def to_json(self) -> dict[str, Any]: ...


def robot_run_tasks(
    study: str,
    params: RobotRuns,
    variants: Sequence[V],
    task_id: Callable[[str, V, int], str],
    inputs: Callable[[str, V, int], TaskJson],
) -> list[Task]:
    """Every robot x variant x run, run-major (so partial results cover every robot); the
    variants of one robot and run share a seed (common random numbers). A task's JSON is
    that of its `inputs` (the study's parameters plus the robot, the variant and the run)."""
    tasks = []
    for run in range(params.runs):
        for robot in params.robots:
            seed = task_seed(params.seed, f"{robot}/run{run}")
            for variant in variants:
                task_params = inputs(robot, variant, run).to_json()
                tasks.append(Task(study, task_id(robot, variant, run), seed, task_params))
    return tasks
