"""Study `rlpower` (thesis ch. 4: RL PoWER A-D on the 12 zoo robots, online)."""

from __future__ import annotations

from sim.study.protocol import StudyDefinition
from sim.study.rlpower.params import RLPowerParams, parse_params
from sim.study.rlpower.report import write_rlpower_report
from sim.study.rlpower.run import make_tasks, run_task

STUDY: StudyDefinition[RLPowerParams] = StudyDefinition(
    "rlpower",
    parse=parse_params,
    tasks=make_tasks,
    run=run_task,
    report=write_rlpower_report,
    params_json=RLPowerParams.to_json,
)
