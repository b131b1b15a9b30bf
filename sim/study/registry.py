"""The studies `python -m sim study` knows, by name, and the one function workers run."""

from __future__ import annotations

import time
from typing import Any

from sim.study.directed import STUDY as DIRECTED
from sim.study.lamarck import STUDY as LAMARCK
from sim.study.names import STUDY_NAMES
from sim.study.online_offline import STUDY as ONLINE_OFFLINE
from sim.study.protocol import Study
from sim.study.rlpower import STUDY as RLPOWER
from sim.study.swap import STUDY as SWAP
from sim.study.tasks import Task, TaskResult

STUDIES: dict[str, Study[Any]] = {
    study.name: study for study in (RLPOWER, ONLINE_OFFLINE, DIRECTED, SWAP, LAMARCK)
}
if tuple(STUDIES) != STUDY_NAMES:
    raise RuntimeError(f"sim.study.names lists {STUDY_NAMES}, the registry has {tuple(STUDIES)}")


def study_named(name: str) -> Study[Any]:
    """A study by name."""
    if name not in STUDIES:
        raise ValueError(f"study {name!r} is not one of {', '.join(STUDY_NAMES)}")
    return STUDIES[name]


def execute(task: Task) -> TaskResult:
    """Run a task in this process (the function every backend ships to its workers)."""
    start, cpu_start = time.perf_counter(), time.process_time()
    summary, records = study_named(task.study).run(task)
    wall_s, cpu_s = time.perf_counter() - start, time.process_time() - cpu_start
    return TaskResult(task.task_id, summary, records, wall_s, cpu_s)
