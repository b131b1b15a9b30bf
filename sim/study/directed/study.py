"""Study `directed` (thesis ch. 6: HyperNEAT CPGs towards a target direction)."""

from __future__ import annotations

from sim.study.directed.params import DirectedParams, parse_params
from sim.study.directed.report import write_directed_report
from sim.study.directed.run import make_tasks, run_task
from sim.study.protocol import StudyDefinition

STUDY: StudyDefinition[DirectedParams] = StudyDefinition(
    "directed",
    parse=parse_params,
    tasks=make_tasks,
    run=run_task,
    report=write_directed_report,
    params_json=DirectedParams.to_json,
)
