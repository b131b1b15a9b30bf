"""Run a study: load its config, skip finished tasks, run the rest on a backend, report.

Progress goes to stderr, one line per finished task (done/total, rate, time left).
`max_tasks` stops after that many new tasks (what an interrupted run leaves behind).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from sim.study.backends import make_backend
from sim.study.config import config_path, load_scale
from sim.study.store import ResultStore
from sim.study.studies import study_definition
from sim.study.tasks import TaskResult

DEFAULT_OUT = Path("study-out")


@dataclass(frozen=True)
class StudyOutcome:
    """What a run did and where its results are."""

    database: Path
    report: Path | None
    total_tasks: int
    resumed_tasks: int
    new_tasks: int
    complete: bool


def _clock(seconds: float) -> str:
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


def run_study(
    study: str,
    scale: str,
    backend: str = "local",
    address: str | None = None,
    out: Path | None = None,
    workers: int | None = None,
    max_tasks: int | None = None,
    config_file: Path | None = None,
    command: str = "",
    progress: TextIO | None = None,
) -> StudyOutcome:
    """Run (or continue) a study at a scale; write the report when every task is done."""
    if progress is None:
        progress = sys.stderr
    definition = study_definition(study)
    path = config_file if config_file is not None else config_path(study)
    params = definition.parse(load_scale(path, study, scale))
    tasks = definition.tasks(params)
    folder = out if out is not None else DEFAULT_OUT / f"{study}-{scale}"
    database = folder / "results.sqlite"
    with ResultStore(database, study, scale, params) as store:
        done = store.finished()
        pending = [t for t in tasks if t.task_id not in done]
        resumed = len(tasks) - len(pending)
        if max_tasks is not None:
            pending = pending[:max_tasks]
        label = f"[{study} {scale}]"
        print(
            f"{label} {len(tasks)} tasks, {resumed} already done, running {len(pending)} "
            f"on {backend}",
            file=progress,
            flush=True,
        )
        seeds = {t.task_id: t.seed for t in tasks}
        new = 0
        if pending:
            runner = make_backend(backend, workers, address)
            start = time.perf_counter()
            try:
                for result in runner.run(pending):
                    store.add(seeds[result.task_id], result)
                    new += 1
                    elapsed = time.perf_counter() - start
                    left = elapsed / new * (len(pending) - new)
                    finished = resumed + new
                    print(
                        f"{label} {finished}/{len(tasks)} ({100 * finished / len(tasks):.0f} %) "
                        f"{result.task_id} {result.wall_s:.1f} s | elapsed {_clock(elapsed)} "
                        f"left ~{_clock(left)}",
                        file=progress,
                        flush=True,
                    )
            finally:
                runner.close()
        results: dict[str, TaskResult] = store.results()
    complete = all(t.task_id in results for t in tasks)
    report = None
    if complete:
        report = definition.report(params, results, folder, command)
        print(f"{label} report: {report}", file=progress, flush=True)
    else:
        print(
            f"{label} {len(results)}/{len(tasks)} tasks done; run again to continue",
            file=progress,
            flush=True,
        )
    return StudyOutcome(database, report, len(tasks), resumed, new, complete)
