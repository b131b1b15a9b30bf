"""The robot's progress and learner state, saved atomically after every evaluation."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from firmware.atomic import write_text_atomic
from firmware.config import ConfigError

CHECKPOINT_VERSION = 1


@dataclass(frozen=True)
class Checkpoint:
    """Evaluations done (valid and invalid), the best fitness, the learner's JSON state and the
    navigator's (None without navigation; files written before it have none)."""

    robot: str
    hinge_count: int
    evaluations: int
    invalid_evaluations: int
    best_fitness: float | None
    learner: dict[str, Any] | None
    navigation: dict[str, Any] | None = None  # firmware.navigation.Navigator.state()

    def to_json(self) -> dict[str, Any]:
        """The checkpoint file's JSON object."""
        return {
            "version": CHECKPOINT_VERSION,
            "robot": self.robot,
            "hinge_count": self.hinge_count,
            "evaluations": self.evaluations,
            "invalid_evaluations": self.invalid_evaluations,
            "best_fitness": self.best_fitness,
            "learner": self.learner,
            "navigation": self.navigation,
        }


def save_checkpoint(path: Path, checkpoint: Checkpoint) -> None:
    """Write the checkpoint atomically: after a crash or power loss it is the old or the new."""
    write_text_atomic(path, json.dumps(checkpoint.to_json(), separators=(",", ":")) + "\n")


def load_checkpoint(path: Path, robot: str, hinge_count: int) -> Checkpoint | None:
    """The saved checkpoint (None when there is none); ConfigError when it is another robot's."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except OSError as error:
        raise ConfigError(f"{path}: cannot read the checkpoint: {error.strerror}") from None
    try:
        data = json.loads(text)
    except ValueError as error:
        raise ConfigError(f"{path}: not a checkpoint (bad JSON: {error})") from None

    def need(name: str, kind: type | tuple[type, ...]) -> Any:
        if not isinstance(data, dict) or not isinstance(data.get(name), kind):
            raise ConfigError(f"{path}: {name}: missing or of the wrong type")
        return data[name]

    if need("version", int) != CHECKPOINT_VERSION:
        raise ConfigError(f"{path}: version {data['version']} is not {CHECKPOINT_VERSION}")
    checkpoint = Checkpoint(
        robot=need("robot", str),
        hinge_count=need("hinge_count", int),
        evaluations=need("evaluations", int),
        invalid_evaluations=need("invalid_evaluations", int),
        best_fitness=None
        if data.get("best_fitness") is None
        else float(need("best_fitness", (int, float))),
        learner=None if data.get("learner") is None else need("learner", dict),
        navigation=None if data.get("navigation") is None else need("navigation", dict),
    )
    if checkpoint.robot != robot or checkpoint.hinge_count != hinge_count:
        raise ConfigError(
            f"{path}: checkpoint of {checkpoint.robot!r} with {checkpoint.hinge_count} hinges, "
            f"this is {robot!r} with {hinge_count}: move the file away to start afresh"
        )
    return checkpoint
