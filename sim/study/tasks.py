"""Tasks: pure functions of (study, parameters, seed, task id), runnable in any process."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Task:
    """One unit of work; `params` is the JSON the study needs (the same on every backend)."""

    study: str
    task_id: str
    seed: int
    params: dict[str, Any]


@dataclass(frozen=True)
class TaskResult:
    """A task's summary row and its per-evaluation records (JSON), plus its wall-clock time."""

    task_id: str
    summary: dict[str, Any]
    records: list[dict[str, Any]]
    wall_s: float


def execute(task: Task) -> TaskResult:
    """Run a task in this process (the function every backend ships to its workers)."""
    from sim.study.studies import study_definition

    start = time.perf_counter()
    summary, records = study_definition(task.study).run(task)
    return TaskResult(task.task_id, summary, records, time.perf_counter() - start)
