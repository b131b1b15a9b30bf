"""A study's results store as open tables: `tasks` and one table per record kind, written as
CSV (the standard library) or Parquet (pyarrow, the `results` extra).

`tasks` has one row per task: its id, the study, scale, seed and wall time, the study's
parameters flattened (`param.` + the config's key, nested tables joined by dots) and the
task's summary flattened. A record table has one row per record: the task id, the record's
index in its task and its fields. Nested objects are flattened with dots; lists are JSON
text. Column names carry their unit (`sim.study.export_columns`); a value is the stored one.
"""

from __future__ import annotations

import csv
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.study.config import StudyConfigError
from sim.study.export_columns import OTHER_RECORDS, record_kinds, summary_columns
from sim.study.store import stored_results, stored_seeds
from sim.study.tasks import TaskResult

FORMATS = ("csv", "parquet")
Cell = bool | int | float | str | None


@dataclass(frozen=True)
class ExportTable:
    """One table: its name, column names and rows (cells of one kind per column)."""

    name: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]


def _scalar(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str)


def flatten(data: Mapping[str, Any], deep: bool = False) -> dict[str, Cell]:
    """Scalars as they are; a nested object as `outer.inner` columns when it holds only
    scalars (or always, if `deep`), else as JSON text; lists as JSON text."""
    flat: dict[str, Cell] = {}
    for key, value in data.items():
        if isinstance(value, Mapping) and (deep or all(map(_scalar, value.values()))):
            for inner, cell in flatten(value, deep).items():
                flat[f"{key}.{inner}"] = cell
        elif _scalar(value):
            flat[key] = value
        else:
            flat[key] = json.dumps(value, sort_keys=True, separators=(",", ":"))
    return flat


def _merged(
    row: dict[str, Cell], flat: dict[str, Cell], renames: Mapping[str, str], prefix: str
) -> None:
    """`flat` into `row`, renamed; a name the row already has gets `prefix`."""
    for key, value in flat.items():
        name = renames.get(key, key)
        row[f"{prefix}.{name}" if name in row else name] = value


def _kind_of(column: list[Cell]) -> type:
    """bool, int (within 64 bits), float (ints and floats mixed) or str (anything else)."""
    values = [v for v in column if v is not None]
    kinds = {type(v) for v in values}
    if kinds <= {bool}:
        return bool
    if kinds <= {int}:
        return int if all(abs(int(v)) < 2**63 for v in values) else str
    if kinds <= {int, float}:
        return float
    return str


def _text(value: Cell) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def _table(name: str, dicts: list[dict[str, Cell]]) -> ExportTable:
    """Columns in first-seen order; a column mixing kinds is made one (int -> float, else
    JSON text), a missing cell is None."""
    columns: dict[str, None] = {}
    for row in dicts:
        columns.update(dict.fromkeys(row))
    kinds = {c: _kind_of([row.get(c) for row in dicts]) for c in columns}
    rows = []
    for row in dicts:
        cells: list[Cell] = []
        for column in columns:
            value = row.get(column)
            if value is not None and kinds[column] is float:
                value = float(value)
            elif value is not None and kinds[column] is str:
                value = _text(value)
            cells.append(value)
        rows.append(tuple(cells))
    return ExportTable(name, tuple(columns), tuple(rows))


def _task_table(
    meta: Mapping[str, Any], results: Mapping[str, TaskResult], seeds: Mapping[str, int]
) -> ExportTable:
    study = str(meta["study"])
    params = {f"param.{k}": v for k, v in flatten(meta["params"], deep=True).items()}
    rows = []
    for task_id in sorted(results):
        row: dict[str, Cell] = {
            "task_id": task_id,
            "study": study,
            "scale": meta["scale"],
            "seed": seeds[task_id],
            "wall_s": results[task_id].wall_s,
            "cpu_s": results[task_id].cpu_s,
            **params,
        }
        _merged(row, flatten(results[task_id].summary), summary_columns(study), "summary")
        rows.append(row)
    return _table("tasks", rows)


def _record_tables(study: str, results: Mapping[str, TaskResult]) -> list[ExportTable]:
    tables: dict[str, list[dict[str, Cell]]] = {}
    kinds = record_kinds(study)
    for task_id in sorted(results):
        kind = next((k for k in kinds if re.search(k.task_ids, task_id)), None)
        name = kind.table if kind is not None else OTHER_RECORDS
        renames = kind.columns if kind is not None else {}
        for index, record in enumerate(results[task_id].records):
            row: dict[str, Cell] = {"task_id": task_id, "record": index}
            _merged(row, flatten(record), renames, "record")
            tables.setdefault(name, []).append(row)
    return [_table(name, rows) for name, rows in tables.items()]


def export_tables(
    meta: Mapping[str, Any], results: Mapping[str, TaskResult], seeds: Mapping[str, int]
) -> list[ExportTable]:
    """`tasks` and one table per record kind of a store (`stored_results`, `stored_seeds`)."""
    return [_task_table(meta, results, seeds), *_record_tables(str(meta["study"]), results)]


def results_file(path: Path) -> Path:
    """A results folder's `results.sqlite`, or the file itself."""
    return path / "results.sqlite" if path.is_dir() else path


def write_csv(table: ExportTable, out: Path) -> Path:
    """`out/NAME.csv`: a header row, then the rows; an empty cell is None, floats written
    exactly (shortest round-trip text)."""
    path = out / f"{table.name}.csv"
    with path.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(table.columns)
        writer.writerows(["" if v is None else v for v in row] for row in table.rows)
    return path


def write_parquet(table: ExportTable, out: Path) -> Path:
    """`out/NAME.parquet` (pyarrow: `pip install '.[results]'`)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise StudyConfigError(
            "Parquet needs pyarrow: pip install -c constraints.txt '.[results]'"
        ) from None
    columns = {name: [row[i] for row in table.rows] for i, name in enumerate(table.columns)}
    path = out / f"{table.name}.parquet"
    pq.write_table(pa.table(columns), path)
    return path


def store_tables(path: Path) -> list[ExportTable]:
    """The tables of a results folder (or its results.sqlite)."""
    database = results_file(path)
    meta, results = stored_results(database)
    if meta["study"] is None:
        raise StudyConfigError(f"{database}: names no study (not a study results file)")
    return export_tables(meta, results, stored_seeds(database))


def export_results(path: Path, fmt: str, out: Path | None = None) -> list[Path]:
    """Every table of the results folder (or file) `path` written to `out` as `fmt`
    (default: `export/` beside the results file); the files written."""
    if fmt not in FORMATS:
        raise StudyConfigError(f"export format {fmt!r} is not one of {', '.join(FORMATS)}")
    tables = store_tables(path)
    folder = out if out is not None else results_file(path).parent / "export"
    folder.mkdir(parents=True, exist_ok=True)
    write = write_csv if fmt == "csv" else write_parquet
    return [write(table, folder) for table in tables]
