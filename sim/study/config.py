"""Study config files (TOML, one per study, one table per scale) and task seeds.

A config file names its study and holds `[scales.NAME]` tables; `ci` and `paper` must be
there. Each study module turns a scale's table into its frozen parameter dataclass and says
which keys it knows: an unknown or mistyped key is an error naming the file and the key.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from firmware.config.fields import (
    ConfigError,
    Integer,
    Kind,
    MismatchError,
    Number,
    Strings,
    Text,
)
from sim.world.servo_models import SERVO_MODELS

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
REQUIRED_SCALES = ("ci", "paper")


class StudyConfigError(ConfigError):
    """A config file that cannot be used; the message names the file and the key (the
    robot's and the arena's readers' error, in the same form: FILE:table.key: expected...)."""


@dataclass(frozen=True)
class ScaleTable:
    """One scale's raw table and where it came from (for error messages)."""

    study: str
    scale: str
    values: Mapping[str, Any]
    where: str

    def get(self, key: str, kind: type | tuple[type, ...], default: Any = None) -> Any:
        """The value of `key` (or `default` when absent and not None), checked against `kind`."""
        if key not in self.values:
            if default is None:
                raise StudyConfigError(f"{self.where}: missing key {key!r}")
            return default
        value = self.values[key]
        if isinstance(value, bool) and bool not in _as_tuple(kind):
            raise StudyConfigError(f"{self.where}.{key}: expected {_names(kind)}, got {value!r}")
        if not isinstance(value, kind):
            raise StudyConfigError(f"{self.where}.{key}: expected {_names(kind)}, got {value!r}")
        return value

    def value(self, key: str, kind: Kind, default: Any = None) -> Any:
        """The value of `key` read as one of the shared field kinds (firmware.config.fields),
        or `default` when absent and not None."""
        if key not in self.values:
            if default is None:
                raise StudyConfigError(f"{self.where}: missing key {key!r}")
            return default
        try:
            return kind.parse(self.values[key])
        except MismatchError as mismatch:
            raise StudyConfigError(f"{self.where}.{key}: {mismatch}") from None

    def positive(self, key: str, default: float | None = None) -> float:
        """A finite number > 0."""
        return float(self.value(key, Number(above=0.0), default))

    def number(self, key: str, default: float | None = None) -> float:
        """A finite number."""
        return float(self.value(key, Number(), default))

    def count(self, key: str, default: int | None = None, low: int = 1) -> int:
        """An integer >= low."""
        return int(self.value(key, Integer(low=low), default))

    def strings(self, key: str, allowed: tuple[str, ...] | None = None) -> tuple[str, ...]:
        """A non-empty list of strings (each one of `allowed` when given)."""
        items: tuple[str, ...] = self.value(key, Strings())
        if not items:
            raise StudyConfigError(f"{self.where}.{key}: expected a non-empty array of strings")
        for item in items:
            if allowed is not None and item not in allowed:
                raise StudyConfigError(
                    f"{self.where}.{key}: expected one of {', '.join(allowed)}, got {item!r}"
                )
        return items

    def servo(self) -> str:
        """The twin's servo model (`servo`, required: a study says which it ran on)."""
        name = str(self.value("servo", Text()))
        if name not in SERVO_MODELS:
            raise StudyConfigError(
                f"{self.where}.servo: expected one of {', '.join(SERVO_MODELS)}, got {name!r}"
            )
        return name

    def check_keys(self, known: tuple[str, ...]) -> None:
        """Refuse keys the study does not know (`servo` is every study's)."""
        unknown = sorted(set(self.values) - set(known) - {"servo"})
        if unknown:
            raise StudyConfigError(f"{self.where}: unknown key {unknown[0]!r}")


def _as_tuple(kind: type | tuple[type, ...]) -> tuple[type, ...]:
    return kind if isinstance(kind, tuple) else (kind,)


def _names(kind: type | tuple[type, ...]) -> str:
    return " or ".join(k.__name__ for k in _as_tuple(kind))


def config_path(study: str) -> Path:
    """The config file shipped for a study (dashes become underscores)."""
    return CONFIG_DIR / f"{study.replace('-', '_')}.toml"


def load_scale(path: Path, study: str, scale: str) -> ScaleTable:
    """One scale of a study's config file."""
    try:
        document = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise StudyConfigError(f"{path}: cannot read ({error.strerror})") from None
    except tomllib.TOMLDecodeError as error:
        raise StudyConfigError(f"{path}: {error}") from None
    named = document.get("study")
    if named != study:
        raise StudyConfigError(f"{path}: study = {named!r}, expected {study!r}")
    scales = document.get("scales")
    if not isinstance(scales, dict):
        raise StudyConfigError(f"{path}: no [scales.*] tables")
    for required in REQUIRED_SCALES:
        if required not in scales:
            raise StudyConfigError(f"{path}: missing [scales.{required}]")
    if scale not in scales:
        raise StudyConfigError(f"{path}: no scale {scale!r} (has {', '.join(sorted(scales))})")
    table = scales[scale]
    if not isinstance(table, dict):
        raise StudyConfigError(f"{path}: scales.{scale} is not a table")
    return ScaleTable(study, scale, table, f"{path.name}:scales.{scale}")


def task_seed(base_seed: int, key: str) -> int:
    """A 63-bit seed from the study's seed and a task key (stable across processes/machines)."""
    digest = hashlib.sha256(key.encode("utf-8")).digest()
    words = [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4)]
    state = np.random.SeedSequence([base_seed, *words]).generate_state(2, dtype=np.uint32)
    return (int(state[0]) << 31) ^ int(state[1])


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no spaces (what the store compares and hashes)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))
