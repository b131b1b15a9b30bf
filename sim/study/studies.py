"""The studies `python -m sim study` knows, each as parse / tasks / run / report functions."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.study.config import ScaleTable
from sim.study.tasks import Task, TaskResult

STUDY_NAMES = ("rlpower", "online-offline", "directed", "swap", "lamarck")


@dataclass(frozen=True)
class StudyDefinition:
    """What a study does at each step of a run."""

    name: str
    parse: Callable[[ScaleTable], dict[str, Any]]  # a scale's table -> checked parameters
    tasks: Callable[[dict[str, Any]], list[Task]]
    run: Callable[[Task], tuple[dict[str, Any], list[dict[str, Any]]]]
    report: Callable[[dict[str, Any], dict[str, TaskResult], Path, str], Path]
    # Tasks made from finished results (params, results so far -> tasks); None: no such step.
    followup: Callable[[dict[str, Any], dict[str, TaskResult]], list[Task]] | None = None


def study_definition(name: str) -> StudyDefinition:
    """A study by name."""
    if name == "rlpower":
        from sim.study import rlpower_study as rl

        return StudyDefinition(name, rl.parse_params, rl.make_tasks, rl.run_task, rl.write_report)
    if name == "online-offline":
        from sim.study import online_offline as oo

        return StudyDefinition(name, oo.parse_params, oo.make_tasks, oo.run_task, oo.write_report)
    if name == "directed":
        from sim.study import directed as dl

        return StudyDefinition(name, dl.parse_params, dl.make_tasks, dl.run_task, dl.write_report)
    if name == "swap":
        from sim.study import swap

        return StudyDefinition(
            name,
            swap.parse_params,
            swap.make_tasks,
            swap.run_task,
            swap.write_report,
            swap.followup_tasks,
        )
    if name == "lamarck":
        from sim.study import lamarck as lm

        return StudyDefinition(name, lm.parse_params, lm.make_tasks, lm.run_task, lm.write_report)
    raise ValueError(f"study {name!r} is not one of {', '.join(STUDY_NAMES)}")
