"""Run a study: load its config, skip finished tasks, run the rest on a backend, report.

Progress goes to stderr, one line per finished task (done/total, rate, time left).
`max_tasks` stops after that many new tasks (what an interrupted run leaves behind).
A study with a `followup` step gets more tasks made from finished results (e.g. evaluate
what the first tasks learned): the runner asks again after each round until nothing is new.
"""

from __future__ import annotations

import itertools
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, TextIO

from sim.study.backends import make_backend
from sim.study.config import config_path, load_scale
from sim.study.protocol import Study
from sim.study.registry import study_named
from sim.study.store import ResultStore
from sim.study.tasks import Task, TaskResult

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


class LoadedStudy(NamedTuple):
    """A study's definition, its parsed scale and the folder of its results."""

    definition: Study[Any]
    params: Any
    folder: Path

    @property
    def database(self) -> Path:
        return self.folder / "results.sqlite"


def load_study(
    study: str, scale: str, out: Path | None = None, config_file: Path | None = None
) -> LoadedStudy:
    """Look up a study, parse its scale from the config (or `config_file`), place its folder."""
    definition = study_named(study)
    path = config_file if config_file is not None else config_path(study)
    params = definition.parse(load_scale(path, study, scale))
    folder = out if out is not None else DEFAULT_OUT / f"{study}-{scale}"
    return LoadedStudy(definition, params, folder)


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
    loaded = load_study(study, scale, out, config_file)
    definition, params, folder = loaded
    database = loaded.database
    label = f"[{study} {scale}]"
    with ResultStore(database, study, scale, definition.params_json(params)) as store:
        results: dict[str, TaskResult] = store.results()
        stored_before = set(results)
        new = 0
        runner = None
        try:
            for round_number in itertools.count():
                tasks = known_tasks(definition, params, results)
                pending = [t for t in tasks if t.task_id not in results]
                done = len(tasks) - len(pending)
                if max_tasks is not None:
                    pending = pending[: max(0, max_tasks - new)]
                if round_number == 0:
                    print(
                        f"{label} {len(tasks)} tasks, {done} already done, "
                        f"running {len(pending)} on {backend}",
                        file=progress,
                        flush=True,
                    )
                elif pending:
                    print(
                        f"{label} {len(pending)} follow-up tasks from finished results "
                        f"({len(tasks)} tasks now)",
                        file=progress,
                        flush=True,
                    )
                if not pending:
                    break
                if runner is None:
                    runner = make_backend(backend, workers, address)
                seeds = {t.task_id: t.seed for t in pending}
                start = time.perf_counter()
                for count, result in enumerate(runner.run(pending), start=1):
                    store.add(seeds[result.task_id], result)
                    new += 1
                    done += 1
                    elapsed = time.perf_counter() - start
                    left = elapsed / count * (len(pending) - count)
                    print(
                        f"{label} {done}/{len(tasks)} ({100 * done / len(tasks):.0f} %) "
                        f"{result.task_id} {result.wall_s:.1f} s | elapsed {_clock(elapsed)} "
                        f"left ~{_clock(left)}",
                        file=progress,
                        flush=True,
                    )
                results = store.results()  # as stored: what a resumed run would see
        finally:
            if runner is not None:
                runner.close()
    resumed = len(stored_before & {t.task_id for t in tasks})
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


def known_tasks(definition: Study[Any], params: Any, results: dict[str, TaskResult]) -> list[Task]:
    """The study's tasks, plus the follow-up tasks its finished results make possible."""
    tasks = definition.tasks(params)
    known = {t.task_id for t in tasks}
    return tasks + [t for t in definition.followup(params, results) if t.task_id not in known]
