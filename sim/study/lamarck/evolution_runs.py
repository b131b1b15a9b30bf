"""The `lamarck` evolution part's results as runs: by (regime, budget), lineages in order."""

from __future__ import annotations

from collections.abc import Sequence

from sim.study.evolution import EvolutionRun, EvolutionSettings, RobotRecord
from sim.study.lamarck.params import LamarckParams
from sim.study.tasks import TaskResult

Runs = dict[tuple[str, int], list[EvolutionRun]]  # (regime, budget) -> lineages


def load_runs(params: LamarckParams, results: dict[str, TaskResult]) -> Runs:
    """Every evolution task's run, by (regime, budget), lineages in order."""
    e = params.part_evolution()
    runs: Runs = {}
    for regime in e.regimes:
        for budget in e.budgets:
            lineages = []
            for lineage in range(e.lineages):
                result = results[f"evolution/{regime}/b{budget}/lineage{lineage}"]
                settings = EvolutionSettings.from_json(result.summary["settings"])
                robots = [RobotRecord.from_json(r) for r in result.records]
                generations = tuple(
                    tuple(r for r in robots if r.generation == g)
                    for g in range(1, settings.generations + 1)
                )
                lineages.append(EvolutionRun(settings, result.summary["seed"], generations))
            runs[(regime, budget)] = lineages
    return runs


def generation_robots(lineages: Sequence[EvolutionRun], generation: int) -> list[RobotRecord]:
    """The robots of one generation (1-based) of every lineage."""
    return [r for run in lineages for r in run.generations[generation - 1]]


def advantage_robots(runs: Runs, budget: int) -> list[tuple[RobotRecord, EvolutionRun]]:
    """The Lamarckian robots of a budget that also learned from scratch, with their runs."""
    return [
        (robot, run)
        for run in runs[("lamarckian", budget)]
        for robot in run.robots()
        if robot.advantage is not None
    ]
