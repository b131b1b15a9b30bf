"""Study `lamarck`'s parameters: one scale of configs/lamarck.toml (a table per part), checked;
the task ids."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Self

from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.learning.hyperneat_settings import HyperNEATSettings
from firmware.learning.seeding import SCHEMES as SEEDING_SCHEMES
from genome.zoo import names as zoo_names
from sim.study.config import ScaleTable, StudyConfigError
from sim.study.cpg_trials import TrialSettings
from sim.study.evolution import INHERITANCES, EvolutionSettings
from sim.study.lamarck.learners import SCHEMES as LEARNER_SCHEMES
from sim.study.lamarck.offspring import OFFSPRING_SCHEMES, family
from sim.study.params import JsonParams

PARTS = ("learners", "offspring", "evolution")
KEYS = ("seed", "evaluation_s", "settle_s", "parts", "hyperneat", "correction", *PARTS)
LEARNER_KEYS = ("robots", "schemes", "runs", "evaluations", "growth_every", "gait_period_s")
OFFSPRING_KEYS = ("ancestors", "generations", "per_generation", "runs", "evaluations", "schemes")
EVOLUTION_KEYS = (
    "lineages",
    "robots",
    "generations",
    "budgets",
    "regimes",
    "scheme",
    "advantage_budgets",
    "min_parts",
    "max_parts",
    "max_outputs",
    "mu_parts",
    "sigma_parts",
    "min_active_hinges",
)


@dataclass(frozen=True)
class LearnersParams(JsonParams):
    """Part `learners`: robots x schemes x runs of `evaluations`."""

    robots: tuple[str, ...]
    schemes: tuple[str, ...]
    runs: int
    evaluations: int
    growth_every: int  # a spline gets one more point every n evaluations
    gait_period_s: float  # the splines' cycle (mpo-spl, cppn-spl)


@dataclass(frozen=True)
class OffspringParams(JsonParams):
    """Part `offspring`: a fixed family, every offspring learning with every scheme."""

    ancestors: tuple[str, ...]
    generations: int
    per_generation: int
    runs: int
    evaluations: int
    schemes: tuple[str, ...]


@dataclass(frozen=True)
class EvolutionParams(JsonParams):
    """Part `evolution`: regimes x budgets x lineages of `robots` robots."""

    lineages: int
    robots: int
    generations: int
    budgets: tuple[int, ...]
    regimes: tuple[str, ...]
    scheme: str
    advantage_budgets: tuple[int, ...]  # Lamarckian children here also learn from scratch
    min_parts: int
    max_parts: int
    max_outputs: int
    mu_parts: float
    sigma_parts: float
    min_active_hinges: int


@dataclass(frozen=True)
class LamarckParams(JsonParams):
    """One scale: the trials and learner every part shares, and the parts that run."""

    seed: int
    servo: str
    evaluation_s: float
    settle_s: float
    parts: tuple[str, ...]
    hyperneat: Mapping[str, Any]  # HyperNEATSettings JSON
    correction: str
    learners: LearnersParams | None = None
    offspring: OffspringParams | None = None
    evolution: EvolutionParams | None = None

    def part_learners(self) -> LearnersParams:
        """Part `learners` (an error when it does not run)."""
        if self.learners is None:
            raise ValueError("lamarck: part learners does not run at this scale")
        return self.learners

    def part_offspring(self) -> OffspringParams:
        """Part `offspring` (an error when it does not run)."""
        if self.offspring is None:
            raise ValueError("lamarck: part offspring does not run at this scale")
        return self.offspring

    def part_evolution(self) -> EvolutionParams:
        """Part `evolution` (an error when it does not run)."""
        if self.evolution is None:
            raise ValueError("lamarck: part evolution does not run at this scale")
        return self.evolution

    def to_json(self) -> dict[str, Any]:
        """The fields as JSON; a part that does not run is left out."""
        return {k: v for k, v in super().to_json().items() if v is not None}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Self:
        """The parameters from `to_json`'s JSON."""
        learners, offspring, evolution = (data.get(part) for part in PARTS)
        return cls(
            seed=data["seed"],
            servo=data["servo"],
            evaluation_s=data["evaluation_s"],
            settle_s=data["settle_s"],
            parts=tuple(data["parts"]),
            hyperneat=data["hyperneat"],
            correction=data["correction"],
            learners=None if learners is None else LearnersParams.from_json(learners),
            offspring=None if offspring is None else OffspringParams.from_json(offspring),
            evolution=None if evolution is None else EvolutionParams.from_json(evolution),
        )


def _part_table(table: ScaleTable, part: str, keys: tuple[str, ...]) -> ScaleTable:
    values = table.get(part, dict)
    sub = ScaleTable(table.study, table.scale, values, f"{table.where}.{part}")
    if "servo" in values:
        raise StudyConfigError(f"{sub.where}.servo: set on the scale's table ({table.where})")
    sub.check_keys(keys)
    return sub


def _counts(table: ScaleTable, key: str) -> tuple[int, ...]:
    items = table.get(key, list)
    if not items or not all(
        isinstance(i, int) and not isinstance(i, bool) and i >= 1 for i in items
    ):
        raise StudyConfigError(f"{table.where}.{key}: expected a non-empty list of integers >= 1")
    if len(set(items)) != len(items):
        raise StudyConfigError(f"{table.where}.{key}: a value appears twice")
    return tuple(int(i) for i in items)


def _learners(table: ScaleTable) -> LearnersParams:
    t = _part_table(table, "learners", LEARNER_KEYS)
    return LearnersParams(
        robots=t.strings("robots", zoo_names()),
        schemes=t.strings("schemes", LEARNER_SCHEMES),
        runs=t.count("runs"),
        evaluations=t.count("evaluations"),
        growth_every=t.count("growth_every", 100),
        # The splines' cycle (mpo-spl, cppn-spl); the thesis gives none: the firmware's default.
        gait_period_s=t.positive("gait_period_s", DEFAULT_PERIOD_S),
    )


def _offspring(table: ScaleTable) -> OffspringParams:
    t = _part_table(table, "offspring", OFFSPRING_KEYS)
    params = OffspringParams(
        ancestors=t.strings("ancestors", zoo_names()),
        generations=t.count("generations"),
        per_generation=t.count("per_generation"),
        runs=t.count("runs"),
        evaluations=t.count("evaluations"),
        schemes=t.strings("schemes", OFFSPRING_SCHEMES),
    )
    if "5+5" not in params.schemes:
        raise StudyConfigError(f"{t.where}.schemes: 5+5 is needed (offspring pass it on)")
    try:
        family(list(params.ancestors), params.generations, params.per_generation, 0)
    except ValueError as error:
        raise StudyConfigError(f"{t.where}: {error}") from None
    return params


def _evolution(table: ScaleTable) -> EvolutionParams:
    t = _part_table(table, "evolution", EVOLUTION_KEYS)
    budgets = _counts(t, "budgets")
    advantage = (
        _counts(t, "advantage_budgets") if "advantage_budgets" in t.values else (max(budgets),)
    )
    if not set(advantage) <= set(budgets):
        raise StudyConfigError(f"{t.where}.advantage_budgets: each must be one of the budgets")
    scheme = str(t.get("scheme", str, "5+5"))
    if scheme not in SEEDING_SCHEMES:
        raise StudyConfigError(f"{t.where}.scheme: one of {', '.join(SEEDING_SCHEMES)}")
    defaults = EvolutionSettings()
    return EvolutionParams(
        lineages=t.count("lineages"),
        robots=t.count("robots", low=2),
        generations=t.count("generations"),
        budgets=budgets,
        regimes=t.strings("regimes", INHERITANCES) if "regimes" in t.values else INHERITANCES,
        scheme=scheme,
        advantage_budgets=advantage,
        min_parts=t.count("min_parts", defaults.min_parts),
        max_parts=t.count("max_parts", defaults.max_parts),
        max_outputs=t.count("max_outputs", defaults.max_outputs),
        mu_parts=t.positive("mu_parts", defaults.mu_parts),
        sigma_parts=t.number("sigma_parts", defaults.sigma_parts),
        min_active_hinges=t.count("min_active_hinges", defaults.min_active_hinges),
    )


def parse_params(table: ScaleTable) -> LamarckParams:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    parts = table.strings("parts", PARTS)
    overrides = table.get("hyperneat", dict, {"population_size": 10})
    try:
        hyperneat = HyperNEATSettings.from_json(dict(overrides), f"{table.where}.hyperneat")
    except ValueError as error:
        raise StudyConfigError(str(error)) from None
    if hyperneat.population_size != 10:
        raise StudyConfigError(
            f"{table.where}.hyperneat.population_size: the 5+5 and 3+3+4 seedings need 10"
        )
    correction = str(table.get("correction", str, "bonferroni"))
    if correction not in ("bonferroni", "holm", "none"):
        raise StudyConfigError(f"{table.where}.correction: bonferroni, holm or none")
    params = LamarckParams(
        seed=int(table.get("seed", int)),
        servo=table.servo(),
        evaluation_s=table.positive("evaluation_s"),
        settle_s=table.number("settle_s", 1.0),
        parts=parts,
        hyperneat=hyperneat.to_json(),
        correction=correction,
        learners=_learners(table) if "learners" in parts else None,
        offspring=_offspring(table) if "offspring" in parts else None,
        evolution=_evolution(table) if "evolution" in parts else None,
    )
    try:
        trial(params.to_json())
        if params.evolution is not None:
            evolution_settings(params.to_json(), params.evolution.budgets[0], "lamarckian")
    except ValueError as error:
        raise StudyConfigError(f"{table.where}: {error}") from None
    return params


def trial(shared: Mapping[str, Any]) -> TrialSettings:
    """The trials of a task (from its JSON: every task carries the shared settings)."""
    return TrialSettings.on(shared["servo"], shared["evaluation_s"], shared["settle_s"])


def evolution_settings(shared: Mapping[str, Any], budget: int, regime: str) -> EvolutionSettings:
    """The `EvolutionSettings` of one evolution task (from the task's JSON)."""
    e = EvolutionParams.from_json(shared["evolution"])
    return EvolutionSettings(
        robots=e.robots,
        generations=e.generations,
        budget=budget,
        inheritance=regime,
        scheme=e.scheme,
        evaluation_s=shared["evaluation_s"],
        settle_s=shared["settle_s"],
        hyperneat=HyperNEATSettings.from_json(shared["hyperneat"]),
        min_parts=e.min_parts,
        max_parts=e.max_parts,
        max_outputs=e.max_outputs,
        mu_parts=e.mu_parts,
        sigma_parts=e.sigma_parts,
        min_active_hinges=e.min_active_hinges,
        scratch_control=regime == "lamarckian" and budget in e.advantage_budgets,
        servo=shared["servo"],
    )


def evolution_task_id(regime: str, budget: int, lineage: int) -> str:
    """`evolution/lamarckian/b100/lineage0`."""
    return f"evolution/{regime}/b{budget}/lineage{lineage}"


def offspring_task_id(run: int) -> str:
    """`offspring/run0`."""
    return f"offspring/run{run}"


def learner_task_id(robot: str, scheme: str, run: int) -> str:
    """`learners/spider9/cppn-cpg/run0`."""
    return f"learners/{robot}/{scheme}/run{run}"
