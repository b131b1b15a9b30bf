"""Reading request input: JSON bodies, numbers, markers and choices, with errors naming fields."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

from flask import Request

from arena.server.api.errors import ApiError

MAX_MARKER = 2**31 - 1
MAX_COORDINATE_M = 1000.0
MAX_HEADING_RAD = 1000.0
MAX_TIME_S = 1e11


def parse_marker(text: str) -> int:
    """A marker id from the URL: a decimal integer 0..2^31-1."""
    if not text.isascii() or not text.isdigit() or len(text) > 10 or int(text) > MAX_MARKER:
        raise ApiError(400, f"marker must be an integer 0..{MAX_MARKER}, got {text[:40]!r}")
    return int(text)


def json_object(request: Request, required: bool = True) -> Mapping[str, Any]:
    """The request body as a JSON object ({} when empty and not required)."""
    raw = request.get_data(cache=True)
    if not raw.strip():
        if required:
            raise ApiError(400, "body: a JSON object is required")
        return {}
    try:
        value = json.loads(raw)
    except (ValueError, RecursionError) as exc:
        raise ApiError(400, f"body: not valid JSON ({str(exc)[:80]})") from exc
    if not isinstance(value, dict):
        raise ApiError(400, "body: must be a JSON object")
    return value


def number(value: object, name: str, low: float, high: float) -> float:
    """A finite JSON number within [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ApiError(400, f"{name}: must be a number")
    try:
        result = float(value)
    except OverflowError as exc:
        raise ApiError(400, f"{name}: out of range") from exc
    if not math.isfinite(result):
        raise ApiError(400, f"{name}: must be finite")
    if not low <= result <= high:
        raise ApiError(400, f"{name}: must be within {low:g}..{high:g}")
    return result


def integer(value: object, name: str, low: int, high: int) -> int:
    """A JSON integer within [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ApiError(400, f"{name}: must be an integer")
    if not low <= value <= high:
        raise ApiError(400, f"{name}: must be within {low}..{high}")
    return value


def text(value: object, name: str, max_length: int) -> str:
    """A non-empty JSON string of at most max_length characters."""
    if not isinstance(value, str) or not value.strip():
        raise ApiError(400, f"{name}: must be a non-empty string")
    if len(value) > max_length:
        raise ApiError(400, f"{name}: at most {max_length} characters")
    return value


def query_number(args: Mapping[str, str], name: str, low: float, high: float) -> float | None:
    """An optional finite number from the query string."""
    raw = args.get(name)
    if raw is None:
        return None
    try:
        value = float(raw)
    except ValueError as exc:
        raise ApiError(400, f"{name}: must be a number, got {raw[:40]!r}") from exc
    return number(value, name, low, high)


def query_integer(args: Mapping[str, str], name: str, low: int, high: int) -> int | None:
    """An optional decimal integer within [low, high] from the query string."""
    raw = args.get(name)
    if raw is None:
        return None
    if not raw.isascii() or not raw.isdigit() or len(raw) > 10:
        raise ApiError(400, f"{name}: must be an integer {low}..{high}, got {raw[:40]!r}")
    return integer(int(raw), name, low, high)
