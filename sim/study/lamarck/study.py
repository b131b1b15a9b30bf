"""Study `lamarck` (thesis ch. 8-10: lifetime learning and its inheritance)."""

from __future__ import annotations

from sim.study.lamarck.params import LamarckParams, parse_params
from sim.study.lamarck.report import write_lamarck_report
from sim.study.lamarck.run import make_tasks, run_task
from sim.study.protocol import StudyDefinition

STUDY: StudyDefinition[LamarckParams] = StudyDefinition(
    "lamarck",
    parse=parse_params,
    tasks=make_tasks,
    run=run_task,
    report=write_lamarck_report,
    params_json=LamarckParams.to_json,
)
