"""Study `swap`'s parameters: one scale of configs/swap.toml, checked; the task ids."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sim.study.config import ScaleTable, StudyConfigError
from sim.study.evolution import EvolutionSettings
from sim.study.params import JsonParams

GROUPS = ("random", "evolved")
KEYS = ("groups", "robots", "seed", "evaluation_s", "settle_s", "evolution")
STUDY_SET_EVOLUTION = ("evaluation_s", "settle_s", "servo")
DEFAULT_LINEAGES = 3


@dataclass(frozen=True)
class SwapParams(JsonParams):
    """One scale: `robots` robots per group, each played with every group member's brain."""

    groups: tuple[str, ...]
    robots: int  # N of the N x N swap matrix
    seed: int
    servo: str
    evaluation_s: float
    settle_s: float
    lineages: int  # of the evolved group
    evolution: Mapping[str, Any]  # EvolutionSettings JSON (with the study's trials)


def parse_params(table: ScaleTable) -> SwapParams:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    groups = table.strings("groups", GROUPS)
    if len(set(groups)) != len(groups):
        raise StudyConfigError(f"{table.where}.groups: a group is listed twice")
    servo = table.servo()
    evaluation_s = table.positive("evaluation_s")
    settle_s = table.number("settle_s", 1.0)
    if settle_s < 0.0:
        raise StudyConfigError(f"{table.where}.settle_s: must be >= 0")
    lineages, evolution = parse_evolution(table, servo, evaluation_s, settle_s)
    params = SwapParams(
        groups=groups,
        robots=table.count("robots", low=2),
        seed=int(table.get("seed", int)),
        servo=servo,
        evaluation_s=evaluation_s,
        settle_s=settle_s,
        lineages=lineages,
        evolution=evolution,
    )
    if "evolved" in groups:
        settings = EvolutionSettings.from_json(params.evolution)
        if params.lineages * settings.robots * settings.generations < params.robots:
            raise StudyConfigError(
                f"{table.where}.evolution: fewer robots are born than the group needs"
            )
    return params


def parse_evolution(
    table: ScaleTable, servo: str, evaluation_s: float, settle_s: float
) -> tuple[int, dict[str, Any]]:
    """(lineages, evolution settings JSON) from the `evolution` table.

    Its keys are `lineages` and those of `sim.study.evolution.EvolutionSettings` (robots,
    generations, budget, hyperneat, body limits, ...); the trials are the study's.
    """
    where = f"{table.where}.evolution"
    evolution = dict(table.get("evolution", dict, {"lineages": DEFAULT_LINEAGES}))
    for key in STUDY_SET_EVOLUTION:
        if key in evolution:
            raise StudyConfigError(f"{where}.{key}: set by the study (its trials), not here")
    lineages = evolution.pop("lineages", DEFAULT_LINEAGES)
    if isinstance(lineages, bool) or not isinstance(lineages, int) or lineages < 1:
        raise StudyConfigError(f"{where}.lineages: expected an integer >= 1, got {lineages!r}")
    settings = {
        **evolution,
        "evaluation_s": evaluation_s,
        "settle_s": settle_s,
        "servo": servo,
    }
    try:
        checked = EvolutionSettings.from_json(settings, where)
    except ValueError as error:
        raise StudyConfigError(str(error)) from None
    return lineages, checked.to_json()


def source_task_ids(params: SwapParams, group: str) -> list[str]:
    """The tasks that make a group's robots: one per random robot, one per lineage."""
    if group == "random":
        return [f"random/robot{k}" for k in range(params.robots)]
    if group == "evolved":
        return [f"evolved/lineage{k}" for k in range(params.lineages)]
    raise ValueError(f"swap: no source for group {group!r}")


def matrix_task_id(group: str, body: int) -> str:
    """`random/body0`: body 0 of the group with every brain."""
    return f"{group}/body{body}"
