"""Reading fields out of JSON genomes and checkpoints, with errors that name the field."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any


def require_object(data: Any, where: str) -> Mapping[str, Any]:
    """`data` as a JSON object, or ValueError naming `where`."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where}: expected an object, got {type(data).__name__}")
    return data


def require_kind(data: Mapping[str, Any], kind: str, where: str) -> None:
    """Check that `data["kind"] == kind`."""
    if data.get("kind") != kind:
        raise ValueError(f"{where}.kind: expected {kind!r}, got {data.get('kind')!r}")


def field(data: Mapping[str, Any], name: str, where: str) -> Any:
    """`data[name]`, or ValueError naming the missing field."""
    if name not in data:
        raise ValueError(f"{where}.{name}: missing")
    return data[name]


def as_float(
    value: Any,
    where: str,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
) -> float:
    """A finite number within [low, high] (or (low, high] with low_open) as float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where}: expected a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{where}: {number} is not finite")
    if number < low or number > high or (low_open and number == low):
        left = "(" if low_open else "["
        raise ValueError(f"{where}: {number} outside {left}{low}, {high}]")
    return number


def as_int(value: Any, where: str, low: int | None = None, high: int | None = None) -> int:
    """An integer within [low, high] (bounds optional)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{where}: expected an integer, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{where}: {value} outside [{low}, {high}]")
    return value


def as_list(value: Any, where: str) -> list[Any]:
    """A JSON array."""
    if not isinstance(value, list | tuple):
        raise ValueError(f"{where}: expected a list, got {type(value).__name__}")
    return list(value)


def as_float_rows(
    value: Any, where: str, low: float = -math.inf, high: float = math.inf
) -> list[list[float]]:
    """A non-empty list of equally long, non-empty lists of numbers within [low, high]."""
    rows = as_list(value, where)
    if not rows:
        raise ValueError(f"{where}: empty")
    result: list[list[float]] = []
    for i, row in enumerate(rows):
        items = as_list(row, f"{where}[{i}]")
        if not items:
            raise ValueError(f"{where}[{i}]: empty")
        if result and len(items) != len(result[0]):
            raise ValueError(f"{where}[{i}]: {len(items)} values, row 0 has {len(result[0])}")
        result.append([as_float(x, f"{where}[{i}][{j}]", low, high) for j, x in enumerate(items)])
    return result
