"""SQLite results of one study run: one row per finished task, one row per evaluation record.

A task's row and its records are written in one transaction, so a run killed at any moment
leaves only whole tasks behind; running again skips them. The file remembers the study,
scale and config it was made with and refuses to mix in results of another config.
"""

from __future__ import annotations

import json
import sqlite3
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import Any

from sim.study.config import StudyConfigError, canonical_json
from sim.study.tasks import TaskResult

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS tasks (
    task_id TEXT PRIMARY KEY,
    seed INTEGER NOT NULL,
    summary TEXT NOT NULL,
    wall_s REAL NOT NULL,
    finished_at REAL NOT NULL,
    cpu_s REAL
);
CREATE TABLE IF NOT EXISTS records (
    task_id TEXT NOT NULL REFERENCES tasks(task_id),
    idx INTEGER NOT NULL,
    data TEXT NOT NULL,
    PRIMARY KEY (task_id, idx)
);
"""


class ResultStore:
    """The results database of one study at one scale."""

    def __init__(self, path: Path, study: str, scale: str, params: dict[str, Any]) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self._db = sqlite3.connect(path)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.executescript(SCHEMA)
        if not _has_cpu_column(self._db):  # a store made before CPU time was recorded
            with self._db:
                self._db.execute("ALTER TABLE tasks ADD COLUMN cpu_s REAL")
        wanted = {"study": study, "scale": scale, "params": canonical_json(params)}
        stored = dict(self._db.execute("SELECT key, value FROM meta").fetchall())
        if stored:
            for key, value in wanted.items():
                if stored.get(key) != value:
                    raise StudyConfigError(
                        f"{path}: holds results of another {key} ({stored.get(key, '?')[:60]}); "
                        "use another --out directory"
                    )
        else:
            with self._db:
                self._db.executemany("INSERT INTO meta VALUES (?, ?)", list(wanted.items()))

    def finished(self) -> set[str]:
        """Ids of the tasks already stored."""
        return {row[0] for row in self._db.execute("SELECT task_id FROM tasks")}

    def add(self, seed: int, result: TaskResult) -> None:
        """Store a finished task and its records atomically."""
        with self._db:
            self._db.execute(
                "INSERT INTO tasks (task_id, seed, summary, wall_s, finished_at, cpu_s) "
                "VALUES (?, ?, ?, ?, ?, ?)",
                (
                    result.task_id,
                    seed,
                    canonical_json(result.summary),
                    result.wall_s,
                    time.time(),
                    result.cpu_s,
                ),
            )
            self._db.executemany(
                "INSERT INTO records VALUES (?, ?, ?)",
                [(result.task_id, i, canonical_json(r)) for i, r in enumerate(result.records)],
            )

    def results(self) -> dict[str, TaskResult]:
        """Every stored task, by id."""
        return _task_results(self._db)

    def close(self) -> None:
        """Close the database."""
        self._db.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


def _has_cpu_column(db: sqlite3.Connection) -> bool:
    return "cpu_s" in {row[1] for row in db.execute("PRAGMA table_info(tasks)")}


def _task_results(db: sqlite3.Connection) -> dict[str, TaskResult]:
    """Every task of a store with its records (cpu_s None where the store has none)."""
    records: dict[str, list[dict[str, Any]]] = {}
    for task_id, _, data in db.execute(
        "SELECT task_id, idx, data FROM records ORDER BY task_id, idx"
    ):
        records.setdefault(task_id, []).append(json.loads(data))
    cpu = "cpu_s" if _has_cpu_column(db) else "NULL"
    return {
        task_id: TaskResult(task_id, json.loads(summary), records.get(task_id, []), wall, cpu_s)
        for task_id, summary, wall, cpu_s in db.execute(
            f"SELECT task_id, summary, wall_s, {cpu} FROM tasks"
        )
    }


@contextmanager
def _read_only(path: Path) -> Iterator[sqlite3.Connection]:
    """The results file opened read-only; a file that is not one is a StudyConfigError."""
    if not path.is_file():
        raise StudyConfigError(f"{path}: no results file")
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        yield db
    except sqlite3.DatabaseError as error:
        raise StudyConfigError(f"{path}: not a study results file ({error})") from None
    finally:
        db.close()


def stored_results(path: Path) -> tuple[dict[str, Any], dict[str, TaskResult]]:
    """A finished (or partial) results file read as it is: its study, scale and params, and
    its tasks (for reports made from another run's results)."""
    with _read_only(path) as db:
        meta = dict(db.execute("SELECT key, value FROM meta").fetchall())
        results = _task_results(db)
    return {
        "study": meta.get("study"),
        "scale": meta.get("scale"),
        "params": json.loads(meta.get("params", "{}")),
    }, results


def stored_seeds(path: Path) -> dict[str, int]:
    """The seed of every task in a results file, by task id."""
    with _read_only(path) as db:
        return dict(db.execute("SELECT task_id, seed FROM tasks").fetchall())
