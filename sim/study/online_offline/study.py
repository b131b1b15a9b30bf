"""Study `online-offline` (thesis ch. 3: evolution of bodies, offline and online)."""

from __future__ import annotations

from sim.study.online_offline.params import OnlineOfflineParams, parse_params
from sim.study.online_offline.report import write_online_offline_report
from sim.study.online_offline.run import make_tasks, run_task
from sim.study.protocol import StudyDefinition

STUDY: StudyDefinition[OnlineOfflineParams] = StudyDefinition(
    "online-offline",
    parse=parse_params,
    tasks=make_tasks,
    run=run_task,
    report=write_online_offline_report,
    params_json=OnlineOfflineParams.to_json,
)
