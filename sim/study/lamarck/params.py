"""Study `lamarck`'s parameters: one scale of configs/lamarck.toml (a table per part), checked;
the task ids."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, Literal

from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.config.fields import ABSENT, Choice, Integer, Nested, Number, Table, declare
from firmware.learning.hyperneat_settings import HyperNEATSettings
from firmware.learning.seeding import SCHEMES as SEEDING_SCHEMES
from genome.zoo import names as zoo_names
from sim.study.config import SERVO, Items, ScaleTable, Settings
from sim.study.cpg_trials import TrialSettings
from sim.study.evolution import INHERITANCES, EvolutionSettings
from sim.study.lamarck.learners import SCHEMES as LEARNER_SCHEMES
from sim.study.lamarck.offspring import OFFSPRING_SCHEMES, family
from sim.study.params import JsonParams, Reader, flat
from sim.study.stats import CORRECTIONS
from sim.study.tasks import Task

Part = Literal["learners", "offspring", "evolution"]
PART = Choice.of(Part)
PARTS: tuple[str, ...] = PART.options
ZOO = Choice(tuple(zoo_names()))
COUNTS = Items(Integer(low=1), unique=True)  # budgets
DEFAULT_HYPERNEAT = HyperNEATSettings(population_size=10)  # the 5+5 and 3+3+4 seedings need 10
_EVOLUTION = EvolutionSettings()  # the body limits' defaults


@dataclass(frozen=True, kw_only=True)
class LearnersParams(JsonParams):
    """Part `learners`: robots x schemes x runs of `evaluations`."""

    robots: tuple[str, ...] = declare(Items(ZOO))
    schemes: tuple[str, ...] = declare(Items(Choice(LEARNER_SCHEMES)))
    runs: int = declare(Integer(low=1))
    evaluations: int = declare(Integer(low=1))
    growth_every: int = declare(
        Integer(low=1), 100, help="a spline gets one more point every n evaluations"
    )
    # The splines' cycle (mpo-spl, cppn-spl); the thesis text gives none. Default: the robot's;
    # the thesis-faithful scales set its simulator's 5 s (configs/lamarck.toml).
    gait_period_s: float = declare(Number(above=0.0), DEFAULT_PERIOD_S)


@dataclass(frozen=True, kw_only=True)
class OffspringParams(JsonParams):
    """Part `offspring`: a fixed family, every offspring learning with every scheme."""

    ancestors: tuple[str, ...] = declare(Items(ZOO))
    generations: int = declare(Integer(low=1))
    per_generation: int = declare(Integer(low=1))
    runs: int = declare(Integer(low=1))
    evaluations: int = declare(Integer(low=1))
    schemes: tuple[str, ...] = declare(Items(Choice(OFFSPRING_SCHEMES)))


def _advantage(table: Table) -> tuple[int, ...]:
    if table.has("advantage_budgets"):
        return tuple(table.value("advantage_budgets", COUNTS))
    return (max(table.value("budgets", COUNTS)),)


@dataclass(frozen=True, kw_only=True)
class EvolutionParams(JsonParams):
    """Part `evolution`: regimes x budgets x lineages of `robots` robots."""

    lineages: int = declare(Integer(low=1))
    robots: int = declare(Integer(low=2))
    generations: int = declare(Integer(low=1))
    budgets: tuple[int, ...] = declare(COUNTS)
    regimes: tuple[str, ...] = declare(Items(Choice(INHERITANCES)), INHERITANCES)
    scheme: str = declare(Choice(tuple(SEEDING_SCHEMES)), "5+5")
    advantage_budgets: tuple[int, ...] = declare(
        COUNTS, help="Lamarckian children here also learn from scratch (default: the largest)"
    )
    min_parts: int = declare(Integer(low=1), _EVOLUTION.min_parts)
    max_parts: int = declare(Integer(low=1), _EVOLUTION.max_parts)
    max_outputs: int = declare(Integer(low=1), _EVOLUTION.max_outputs)
    mu_parts: float = declare(Number(above=0.0), _EVOLUTION.mu_parts)
    sigma_parts: float = declare(Number(low=0.0), _EVOLUTION.sigma_parts)
    min_active_hinges: int = declare(Integer(low=1), _EVOLUTION.min_active_hinges)

    @classmethod
    def readers(cls) -> dict[str, Reader]:
        """`advantage_budgets`: the largest budget when not given."""
        return {"advantage_budgets": _advantage}


@dataclass(frozen=True, kw_only=True)
class SharedParams(JsonParams):
    """What every part shares (and each of its tasks carries): the trials and the learner."""

    seed: int = declare(Integer(low=0))
    servo: str = declare(SERVO)
    evaluation_s: float = declare(Number(above=0.0))
    settle_s: float = declare(Number(), 1.0)
    hyperneat: Mapping[str, Any] = declare(
        Settings(HyperNEATSettings.from_json, as_json=True),
        factory=DEFAULT_HYPERNEAT.to_json,
        help="HyperNEATSettings JSON",
    )

    def trial(self) -> TrialSettings:
        """The trials of every part."""
        return TrialSettings.on(self.servo, self.evaluation_s, self.settle_s)

    def hyperneat_settings(self) -> HyperNEATSettings:
        """The learner's settings."""
        return HyperNEATSettings.from_json(self.hyperneat)

    def shared(self) -> SharedParams:
        """Only the shared settings (what a task carries of the scale's)."""
        return SharedParams(**{f.name: getattr(self, f.name) for f in fields(SharedParams)})


def _part(name: str, cls: type[JsonParams]) -> Reader:
    """A part's table, read when the part runs (another part's table is left alone)."""

    def reader(table: Table) -> Any:
        if name not in table.value("parts", Items(PART)):
            table.used.add(name)
            return ABSENT
        return cls.from_table(table.child(name))

    return reader


@dataclass(frozen=True, kw_only=True)
class LamarckParams(SharedParams):
    """One scale: the trials and learner every part shares, and the parts that run."""

    parts: tuple[str, ...] = declare(Items(PART))
    correction: str = declare(Choice(CORRECTIONS), "bonferroni")
    learners: LearnersParams | None = None
    offspring: OffspringParams | None = None
    evolution: EvolutionParams | None = None

    @classmethod
    def readers(cls) -> dict[str, Reader]:
        """The parts' tables."""
        return {
            "learners": _part("learners", LearnersParams),
            "offspring": _part("offspring", OffspringParams),
            "evolution": _part("evolution", EvolutionParams),
        }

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


@dataclass(frozen=True, kw_only=True)
class LearnersTask(JsonParams):
    """A `learners` task's inputs: the shared settings, the part's, a robot, scheme and run."""

    shared: SharedParams = flat(SharedParams)
    part: str = declare(Choice(("learners",)))
    learners: LearnersParams = declare(Nested(LearnersParams))
    robot: str = declare(ZOO)
    scheme: str = declare(Choice(LEARNER_SCHEMES))
    run: int = declare(Integer(low=0))


@dataclass(frozen=True, kw_only=True)
class OffspringTask(JsonParams):
    """An `offspring` task's inputs: the shared settings, the part's and the run."""

    shared: SharedParams = flat(SharedParams)
    part: str = declare(Choice(("offspring",)))
    offspring: OffspringParams = declare(Nested(OffspringParams))
    run: int = declare(Integer(low=0))


@dataclass(frozen=True, kw_only=True)
class EvolutionTask(JsonParams):
    """An `evolution` task's inputs: the shared settings, the part's, regime, budget, lineage."""

    shared: SharedParams = flat(SharedParams)
    part: str = declare(Choice(("evolution",)))
    evolution: EvolutionParams = declare(Nested(EvolutionParams))
    regime: str = declare(Choice(INHERITANCES))
    budget: int = declare(Integer(low=1))
    lineage: int = declare(Integer(low=0))

    @classmethod
    def readers(cls) -> dict[str, Reader]:
        """The part's table (with its own readers)."""
        return {"evolution": lambda table: EvolutionParams.from_table(table.child("evolution"))}

    def settings(self) -> EvolutionSettings:
        """The `EvolutionSettings` of this task's evolution."""
        return evolution_settings(self.shared, self.evolution, self.budget, self.regime)


LamarckTask = LearnersTask | OffspringTask | EvolutionTask


def lamarck_task(task: Task) -> LamarckTask:
    """A task's inputs, decoded once from its JSON (its `part` says which)."""
    part = Table(task.params, f"task {task.task_id}").value("part", PART)
    if part == "learners":
        return LearnersTask.of_task(task)
    if part == "offspring":
        return OffspringTask.of_task(task)
    return EvolutionTask.of_task(task)


def parse_params(table: ScaleTable) -> LamarckParams:
    """Checked parameters of one scale."""
    retired = {
        (f"{table.where}.{part}", "servo"): f"set on the scale's table ({table.where})"
        for part in PARTS
    }
    params = table.parse(LamarckParams.from_table, retired)
    if params.hyperneat["population_size"] != DEFAULT_HYPERNEAT.population_size:
        raise table.fail("hyperneat.population_size", "the 5+5 and 3+3+4 seedings need 10")
    if params.offspring is not None:
        if "5+5" not in params.offspring.schemes:
            raise table.fail("offspring.schemes", "5+5 is needed (offspring pass it on)")
        o = params.offspring
        try:
            family(list(o.ancestors), o.generations, o.per_generation, 0)
        except ValueError as error:
            raise table.fail("offspring", str(error)) from None
    e = params.evolution
    if e is not None and not set(e.advantage_budgets) <= set(e.budgets):
        raise table.fail("evolution.advantage_budgets", "each must be one of the budgets")
    try:
        params.trial()
        if e is not None:
            evolution_settings(params, e, e.budgets[0], "lamarckian")
    except ValueError as error:
        raise table.fail(None, str(error)) from None
    return params


def evolution_settings(
    shared: SharedParams, e: EvolutionParams, budget: int, regime: str
) -> EvolutionSettings:
    """The `EvolutionSettings` of one evolution task."""
    return EvolutionSettings(
        robots=e.robots,
        generations=e.generations,
        budget=budget,
        inheritance=regime,  # type: ignore[arg-type]
        scheme=e.scheme,  # type: ignore[arg-type]
        evaluation_s=shared.evaluation_s,
        settle_s=shared.settle_s,
        hyperneat=shared.hyperneat_settings(),
        min_parts=e.min_parts,
        max_parts=e.max_parts,
        max_outputs=e.max_outputs,
        mu_parts=e.mu_parts,
        sigma_parts=e.sigma_parts,
        min_active_hinges=e.min_active_hinges,
        scratch_control=regime == "lamarckian" and budget in e.advantage_budgets,
        servo=shared.servo,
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
