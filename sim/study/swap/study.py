"""Study `swap` (thesis ch. 7: the body-brain swap)."""

from __future__ import annotations

from sim.study.protocol import StudyDefinition
from sim.study.swap.params import SwapParams, parse_params
from sim.study.swap.report import write_swap_report
from sim.study.swap.run import followup_tasks, make_tasks, run_task

STUDY: StudyDefinition[SwapParams] = StudyDefinition(
    "swap",
    parse=parse_params,
    tasks=make_tasks,
    run=run_task,
    report=write_swap_report,
    followup=followup_tasks,
    params_json=SwapParams.to_json,
)
