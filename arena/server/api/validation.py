"""Reading request input: JSON bodies, numbers, markers and choices, with errors naming fields.

Numbers, integers and strings are read by the same field kinds as robot.toml and arena.toml
(firmware.config.fields), so a body's `fixes[2].x` is refused in the same words as a file's.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from flask import Request

from arena.server.api.errors import ApiError
from firmware.config.fields import Integer, Kind, MismatchError, Number, Text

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


def _as(kind: Kind, value: object, name: str) -> Any:
    """`value` read as a declared field kind (firmware.config.fields), or a 400 naming it."""
    try:
        return kind.parse(value)
    except MismatchError as mismatch:
        raise ApiError(400, f"{name}: {mismatch}") from None


def number(value: object, name: str, low: float, high: float) -> float:
    """A finite JSON number within [low, high]."""
    result: float = _as(Number(low, high), value, name)
    return result


def integer(value: object, name: str, low: int, high: int) -> int:
    """A JSON integer within [low, high]."""
    result: int = _as(Integer(low, high), value, name)
    return result


def text(value: object, name: str, max_length: int) -> str:
    """A non-empty JSON string of at most max_length characters."""
    result: str = _as(Text(nonempty=True, max_length=max_length), value, name)
    return result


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
