"""Study `directed` (thesis ch. 6: HyperNEAT CPGs towards a target direction)."""

from __future__ import annotations

from typing import Any

from sim.study.directed.report import write_directed_report
from sim.study.directed.run import make_tasks, parse_params, run_task
from sim.study.protocol import StudyDefinition

STUDY: StudyDefinition[dict[str, Any]] = StudyDefinition(
    "directed",
    parse=parse_params,
    tasks=make_tasks,
    run=run_task,
    report=write_directed_report,
)
