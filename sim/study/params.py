"""Frozen parameter dataclasses of the studies, to and from the JSON the store and tasks hold.

A study's parameters are written once, as fields; `to_json` gives the dict the results store
compares (tuples as lists, so it equals what the config parsers always stored) and
`from_json` reads them back from a task's JSON, ignoring the task's own keys.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any, Self


def _to_json(value: Any) -> Any:
    if isinstance(value, JsonParams):
        return value.to_json()
    if isinstance(value, tuple | list):
        return [_to_json(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _to_json(v) for k, v in value.items()}
    return value


class JsonParams:
    """A frozen dataclass of JSON values (tuples for lists)."""

    def to_json(self) -> dict[str, Any]:
        """The fields as JSON (what `canonical_json` hashes in the store)."""
        return {f.name: _to_json(getattr(self, f.name)) for f in fields(self)}  # type: ignore[arg-type]

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Self:
        """The fields from `data` (lists become tuples; other keys are left alone)."""
        values = {f.name: data[f.name] for f in fields(cls)}  # type: ignore[arg-type]
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
