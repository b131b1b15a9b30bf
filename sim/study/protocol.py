"""What every study is: a scale's table parsed, tasks made and run, a report, a follow-up."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, Protocol, TypeVar

from sim.study.config import ScaleTable
from sim.study.tasks import Task, TaskResult

Summary = dict[str, Any]
Records = list[dict[str, Any]]
P = TypeVar("P")


class Study(Protocol[P]):
    """One thesis study; `P` is its checked parameters (what the store remembers as JSON)."""

    @property
    def name(self) -> str:
        """The name `python -m sim study NAME` takes."""
        ...

    def parse(self, table: ScaleTable) -> P:
        """A scale's table -> checked parameters (errors name the file and key)."""
        ...

    def params_json(self, params: P) -> dict[str, Any]:
        """The parameters as the results store compares them."""
        ...

    def tasks(self, params: P) -> list[Task]:
        """Every task known before any result."""
        ...

    def run(self, task: Task) -> tuple[Summary, Records]:
        """One task, in any process: its summary and records."""
        ...

    def followup(self, params: P, results: dict[str, TaskResult]) -> list[Task]:
        """Tasks made from finished results ([] for a study without such a step)."""
        ...

    def report(self, params: P, results: dict[str, TaskResult], out: Path, command: str) -> Path:
        """report.md (and figures) in `out`, from every finished task."""
        ...


def _no_followup(params: Any, results: dict[str, TaskResult]) -> list[Task]:
    return []


def _as_json(params: Any) -> dict[str, Any]:
    return dict(params)


@dataclass(frozen=True)
class StudyDefinition(Generic[P]):
    """A study made of its functions (what each study package exports as `STUDY`)."""

    name: str
    parse: Callable[[ScaleTable], P]
    tasks: Callable[[P], list[Task]]
    run: Callable[[Task], tuple[Summary, Records]]
    report: Callable[[P, dict[str, TaskResult], Path, str], Path]
    followup: Callable[[P, dict[str, TaskResult]], list[Task]] = _no_followup
    params_json: Callable[[P], dict[str, Any]] = _as_json
