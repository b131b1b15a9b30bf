"""An interim report of a study that is still running: its first complete runs, nothing run.

Studies with `runs` make their tasks run-major with a seed per robot and run that does not
depend on how many runs there are (sim.study.tasks.robot_run_tasks), so the results of the
first k runs are exactly what the same scale with `runs = k` would give. The interim report
is that scale's report, for the largest k whose every task (and follow-up) is stored; it goes
to OUT/interim so the study's own report, written when every task is done, is not touched.
A ch. 4 decide run takes hours: this shows its first runs while it goes on.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from sim.study.runner import known_tasks, load_study
from sim.study.store import ResultStore
from sim.study.tasks import TaskResult

INTERIM_FOLDER = "interim"


def complete_runs(definition: Any, params: Any, results: dict[str, TaskResult]) -> int:
    """The largest k such that every task of the first k runs (and its follow-ups) is stored."""
    complete = 0
    for runs in range(1, params.runs + 1):
        tasks = known_tasks(definition, dataclasses.replace(params, runs=runs), results)
        if not all(t.task_id in results for t in tasks):
            break
        complete = runs
    return complete


def interim_report(
    study: str,
    scale: str,
    out: Path | None = None,
    config_file: Path | None = None,
    command: str = "",
) -> Path:
    """Write the report of the study's complete runs to OUT/interim; its path.

    ValueError (naming the study or the store) when the study has no runs, the store does
    not exist, or not even the first run is complete.
    """
    loaded = load_study(study, scale, out, config_file)
    definition, params, folder = loaded
    database = loaded.database
    fields = dataclasses.fields(params) if dataclasses.is_dataclass(params) else ()
    if "runs" not in {f.name for f in fields}:
        raise ValueError(f"study {study}: its tasks are not made in runs, so it has no interim")
    if not database.is_file():
        raise ValueError(f"{database}: no results store (run the study first)")
    with ResultStore(database, study, scale, definition.params_json(params)) as store:
        results = store.results()
    runs = complete_runs(definition, params, results)
    if runs == 0:
        raise ValueError(
            f"{database}: the first run is not complete yet ({len(results)} tasks stored)"
        )
    first = dataclasses.replace(params, runs=runs)
    ids = {t.task_id for t in known_tasks(definition, first, results)}
    subset = {task_id: results[task_id] for task_id in ids}
    made_by = f"{command} (interim: the first {runs} of {params.runs} runs, {len(subset)} tasks)"
    return definition.report(first, subset, folder / INTERIM_FOLDER, made_by.strip())
