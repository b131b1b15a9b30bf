"""Study `directed`'s parameters: one scale of configs/directed.toml, checked; the task ids."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from firmware.learning.hyperneat_settings import HyperNEATSettings
from sim.study.config import ScaleTable, StudyConfigError
from sim.study.params import JsonParams

# The nine robots of Figure 6.1 by size group (§6.2.3).
SIZE_GROUPS: dict[str, tuple[str, ...]] = {
    "small": ("spider9", "gecko7", "babyA"),
    "medium": ("spider13", "gecko12", "babyB"),
    "large": ("spider17", "gecko17", "babyC"),
}
CH6_SUITE: tuple[str, ...] = tuple(r for group in SIZE_GROUPS.values() for r in group)
KEYS = (
    "robots",
    "targets_deg",
    "runs",
    "population",
    "generations",
    "evaluation_s",
    "settle_s",
    "trajectory_every",
    "seed",
    "hyperneat",
)
FIXED_HYPERNEAT = ("population_size",)
MAX_TARGET_DEG = 180.0


def size_group(robot: str) -> str:
    """small, medium or large (§6.2.3)."""
    for group, robots in SIZE_GROUPS.items():
        if robot in robots:
            return group
    raise ValueError(f"directed: {robot!r} is not one of the ch. 6 robots")


def _targets(table: ScaleTable) -> tuple[float, ...]:
    values = table.get("targets_deg", list)
    if not values or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in values
    ):
        raise StudyConfigError(f"{table.where}.targets_deg: expected a non-empty list of numbers")
    targets = [float(v) for v in values]
    for value in targets:
        if not -MAX_TARGET_DEG <= value <= MAX_TARGET_DEG:
            raise StudyConfigError(f"{table.where}.targets_deg: {value:g} not in [-180, 180]")
    if len(set(targets)) != len(targets):
        raise StudyConfigError(f"{table.where}.targets_deg: a target is listed twice")
    return tuple(targets)


@dataclass(frozen=True)
class DirectedParams(JsonParams):
    """One scale: robots x targets x runs, each a HyperNEAT run of `generations`."""

    robots: tuple[str, ...]
    servo: str
    targets_deg: tuple[float, ...]  # counter-clockwise from the start heading
    runs: int
    population: int
    generations: int
    evaluation_s: float
    settle_s: float
    trajectory_every: int  # the summary's trajectory keeps every n-th sample
    seed: int
    hyperneat: Mapping[str, Any]  # the learner's settings the file overrides

    def hyperneat_settings(self) -> HyperNEATSettings:
        """The learner's settings: the file's overrides plus the study's population."""
        return HyperNEATSettings.from_json({**self.hyperneat, "population_size": self.population})


def parse_params(table: ScaleTable) -> DirectedParams:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    overrides = table.get("hyperneat", dict, {})
    for key in FIXED_HYPERNEAT:
        if key in overrides:
            raise StudyConfigError(f"{table.where}.hyperneat.{key}: set by the study's population")
    params = DirectedParams(
        robots=table.strings("robots", CH6_SUITE),
        servo=table.servo(),
        targets_deg=_targets(table),
        runs=table.count("runs"),
        population=table.count("population", low=2),
        generations=table.count("generations"),
        evaluation_s=table.positive("evaluation_s"),
        settle_s=table.number("settle_s", 1.0),
        trajectory_every=table.count("trajectory_every", 5),
        seed=int(table.get("seed", int)),
        hyperneat=dict(overrides),
    )
    if params.settle_s < 0.0:
        raise StudyConfigError(f"{table.where}.settle_s: must be >= 0")
    try:
        params.hyperneat_settings()
    except ValueError as error:
        raise StudyConfigError(f"{table.where}.hyperneat: {error}") from None
    return params


def target_label(target_deg: float) -> str:
    """`-40` or `12.5` (as in task ids and tables)."""
    return f"{target_deg:g}"


def task_id(robot: str, target_deg: float, run: int) -> str:
    """`spider9/-40/run0`."""
    return f"{robot}/{target_label(target_deg)}/run{run}"
