"""Study `lamarck` (thesis ch. 8-10): lifetime learning, Lamarckian and Darwinian evolution.

Three parts, each its own tasks (task ids start with the part):

- `learners` (§8.2, §8.3.1, Fig. 8.4, Table 8.1): the four learner-controller combinations
  (`lamarck_learners`) on hand-designed zoo robots. Task = robot x scheme x run; the schemes
  of one robot and run share a seed.
- `offspring` (§8.2.3, §8.3.2-8.3.3, Fig. 8.5, 8.6, Table 8.2): a fixed family of offspring of
  the zoo ancestors learns with initial / non-parent / 5+5 / 3+3+4 seeding
  (`lamarck_offspring`). Task = one replicate run over the whole family (the chain of
  inherited learners runs through it).
- `evolution` (ch. 9-10, Fig. 9.5, 9.6, 10.7-10.14, Tables 9.1, 9.2, 10.1): lineages evolve
  under Lamarckian and Darwinian inheritance for each learning budget (`evolution.evolve`).
  Task = regime x budget x lineage; a lineage's seed is the same for both regimes and every
  budget, so they all start from the same generation 1 (as in the thesis). Lamarckian runs of
  the `advantage_budgets` also learn each child from scratch for the Lamarckian advantage.

Every evaluation is an isolated trial (`cpg_trials`) on the scale's servo model (`servo`, on the
scale's table, not its part tables): fitness = straight-line speed. Records carry the
plausibility figures (sim.plausibility): per evaluation for `learners`, of the best trial of a
learning for `offspring` and of the trial that gave a robot its fitness for `evolution`.
"""

from __future__ import annotations

from typing import Any

from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.learning.hyperneat import HyperNEATSettings
from firmware.learning.seeding import SCHEMES as SEEDING_SCHEMES
from genome.formats import read_genome
from genome.zoo import names as zoo_names
from sim.study.config import ScaleTable, StudyConfigError, task_seed
from sim.study.cpg_trials import TrialSettings
from sim.study.evolution import INHERITANCES, EvolutionSettings, evolve
from sim.study.lamarck.learners import SCHEMES as LEARNER_SCHEMES
from sim.study.lamarck.learners import learn
from sim.study.lamarck.offspring import OFFSPRING_SCHEMES, family, run_family
from sim.study.tasks import Task

STUDY = "lamarck"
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


def _part_table(table: ScaleTable, part: str, keys: tuple[str, ...]) -> ScaleTable:
    values = table.get(part, dict)
    sub = ScaleTable(table.study, table.scale, values, f"{table.where}.{part}")
    if "servo" in values:
        raise StudyConfigError(f"{sub.where}.servo: set on the scale's table ({table.where})")
    sub.check_keys(keys)
    return sub


def _counts(table: ScaleTable, key: str) -> list[int]:
    items = table.get(key, list)
    if not items or not all(
        isinstance(i, int) and not isinstance(i, bool) and i >= 1 for i in items
    ):
        raise StudyConfigError(f"{table.where}.{key}: expected a non-empty list of integers >= 1")
    if len(set(items)) != len(items):
        raise StudyConfigError(f"{table.where}.{key}: a value appears twice")
    return [int(i) for i in items]


def _learners(table: ScaleTable) -> dict[str, Any]:
    t = _part_table(table, "learners", LEARNER_KEYS)
    return {
        "robots": list(t.strings("robots", zoo_names())),
        "schemes": list(t.strings("schemes", LEARNER_SCHEMES)),
        "runs": t.count("runs"),
        "evaluations": t.count("evaluations"),
        "growth_every": t.count("growth_every", 100),
        # The splines' cycle (mpo-spl, cppn-spl); the thesis gives none: the firmware's default.
        "gait_period_s": t.positive("gait_period_s", DEFAULT_PERIOD_S),
    }


def _offspring(table: ScaleTable) -> dict[str, Any]:
    t = _part_table(table, "offspring", OFFSPRING_KEYS)
    params: dict[str, Any] = {
        "ancestors": list(t.strings("ancestors", zoo_names())),
        "generations": t.count("generations"),
        "per_generation": t.count("per_generation"),
        "runs": t.count("runs"),
        "evaluations": t.count("evaluations"),
        "schemes": list(t.strings("schemes", OFFSPRING_SCHEMES)),
    }
    if "5+5" not in params["schemes"]:
        raise StudyConfigError(f"{t.where}.schemes: 5+5 is needed (offspring pass it on)")
    try:
        family(params["ancestors"], params["generations"], params["per_generation"], 0)
    except ValueError as error:
        raise StudyConfigError(f"{t.where}: {error}") from None
    return params


def _evolution(table: ScaleTable) -> dict[str, Any]:
    t = _part_table(table, "evolution", EVOLUTION_KEYS)
    budgets = _counts(t, "budgets")
    advantage = (
        _counts(t, "advantage_budgets") if "advantage_budgets" in t.values else [max(budgets)]
    )
    if not set(advantage) <= set(budgets):
        raise StudyConfigError(f"{t.where}.advantage_budgets: each must be one of the budgets")
    scheme = str(t.get("scheme", str, "5+5"))
    if scheme not in SEEDING_SCHEMES:
        raise StudyConfigError(f"{t.where}.scheme: one of {', '.join(SEEDING_SCHEMES)}")
    defaults = EvolutionSettings()
    return {
        "lineages": t.count("lineages"),
        "robots": t.count("robots", low=2),
        "generations": t.count("generations"),
        "budgets": budgets,
        "regimes": list(t.strings("regimes", INHERITANCES))
        if "regimes" in t.values
        else list(INHERITANCES),
        "scheme": scheme,
        "advantage_budgets": advantage,
        "min_parts": t.count("min_parts", defaults.min_parts),
        "max_parts": t.count("max_parts", defaults.max_parts),
        "max_outputs": t.count("max_outputs", defaults.max_outputs),
        "mu_parts": t.positive("mu_parts", defaults.mu_parts),
        "sigma_parts": float(t.get("sigma_parts", (int, float), defaults.sigma_parts)),
        "min_active_hinges": t.count("min_active_hinges", defaults.min_active_hinges),
    }


def parse_params(table: ScaleTable) -> dict[str, Any]:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    parts = list(table.strings("parts", PARTS))
    overrides = table.get("hyperneat", dict, {"population_size": 10})
    try:
        hyperneat = HyperNEATSettings.from_json(dict(overrides), f"{table.where}.hyperneat")
    except ValueError as error:
        raise StudyConfigError(str(error)) from None
    if hyperneat.population_size != 10:
        raise StudyConfigError(
            f"{table.where}.hyperneat.population_size: the 5+5 and 3+3+4 seedings need 10"
        )
    params: dict[str, Any] = {
        "seed": int(table.get("seed", int)),
        "servo": table.servo(),
        "evaluation_s": table.positive("evaluation_s"),
        "settle_s": float(table.get("settle_s", (int, float), 1.0)),
        "parts": parts,
        "hyperneat": hyperneat.to_json(),
        "correction": str(table.get("correction", str, "bonferroni")),
    }
    if params["correction"] not in ("bonferroni", "holm", "none"):
        raise StudyConfigError(f"{table.where}.correction: bonferroni, holm or none")
    for part, parse in (
        ("learners", _learners),
        ("offspring", _offspring),
        ("evolution", _evolution),
    ):
        if part in parts:
            params[part] = parse(table)
    try:
        _trial(params)
        if "evolution" in parts:
            evolution_settings(params, params["evolution"]["budgets"][0], "lamarckian")
    except ValueError as error:
        raise StudyConfigError(f"{table.where}: {error}") from None
    return params


def evolution_settings(params: dict[str, Any], budget: int, regime: str) -> EvolutionSettings:
    """The `EvolutionSettings` of one evolution task."""
    e = params["evolution"]
    return EvolutionSettings(
        robots=e["robots"],
        generations=e["generations"],
        budget=budget,
        inheritance=regime,
        scheme=e["scheme"],
        evaluation_s=params["evaluation_s"],
        settle_s=params["settle_s"],
        hyperneat=HyperNEATSettings.from_json(params["hyperneat"]),
        min_parts=e["min_parts"],
        max_parts=e["max_parts"],
        max_outputs=e["max_outputs"],
        mu_parts=e["mu_parts"],
        sigma_parts=e["sigma_parts"],
        min_active_hinges=e["min_active_hinges"],
        scratch_control=regime == "lamarckian" and budget in e["advantage_budgets"],
        servo=params["servo"],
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


def _shared(params: dict[str, Any], part: str) -> dict[str, Any]:
    keys = ("seed", "servo", "evaluation_s", "settle_s", "hyperneat")
    return {"part": part, **{k: params[k] for k in keys}, part: params[part]}


def make_tasks(params: dict[str, Any]) -> list[Task]:
    """Evolution tasks first (the longest), then offspring runs, then learner runs."""
    tasks: list[Task] = []
    base = params["seed"]
    if "evolution" in params["parts"]:
        e = params["evolution"]
        shared = _shared(params, "evolution")
        for budget in sorted(e["budgets"], reverse=True):
            for lineage in range(e["lineages"]):
                seed = task_seed(base, f"evolution/lineage{lineage}")
                for regime in e["regimes"]:
                    task_params = {**shared, "regime": regime, "budget": budget, "lineage": lineage}
                    tid = evolution_task_id(regime, budget, lineage)
                    tasks.append(Task(STUDY, tid, seed, task_params))
    if "offspring" in params["parts"]:
        shared = _shared(params, "offspring")
        for run in range(params["offspring"]["runs"]):
            seed = task_seed(base, f"offspring/run{run}")
            tasks.append(Task(STUDY, offspring_task_id(run), seed, {**shared, "run": run}))
    if "learners" in params["parts"]:
        lp = params["learners"]
        shared = _shared(params, "learners")
        for run in range(lp["runs"]):
            for robot in lp["robots"]:
                seed = task_seed(base, f"learners/{robot}/run{run}")
                for scheme in lp["schemes"]:
                    task_params = {**shared, "robot": robot, "scheme": scheme, "run": run}
                    tid = learner_task_id(robot, scheme, run)
                    tasks.append(Task(STUDY, tid, seed, task_params))
    return tasks


def _trial(p: dict[str, Any]) -> TrialSettings:
    return TrialSettings.on(p["servo"], p["evaluation_s"], p["settle_s"])


def run_task(task: Task) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """One task of any part; (summary, records)."""
    p = task.params
    hyperneat = HyperNEATSettings.from_json(p["hyperneat"])
    if p["part"] == "learners":
        lp = p["learners"]
        body = read_genome(p["robot"]).body
        records = learn(
            p["scheme"],
            body,
            lp["evaluations"],
            _trial(p),
            task.seed,
            hyperneat,
            lp["growth_every"],
            lp["gait_period_s"],
        )
        summary = {
            "part": "learners",
            "robot": p["robot"],
            "scheme": p["scheme"],
            "run": p["run"],
            "best_m_s": records[-1]["best_m_s"],
            "invalid": sum(1 for r in records if r["invalid"]),
        }
        return summary, records
    if p["part"] == "offspring":
        op = p["offspring"]
        members = family(
            op["ancestors"], op["generations"], op["per_generation"], task_seed(p["seed"], "family")
        )
        records = run_family(
            members, op["schemes"], op["evaluations"], _trial(p), hyperneat, task.seed
        )
        summary = {
            "part": "offspring",
            "run": p["run"],
            "family": [m.to_json() for generation in members for m in generation],
        }
        return summary, records
    if p["part"] == "evolution":
        settings = evolution_settings(p, p["budget"], p["regime"])
        run = evolve(settings, task.seed)
        summary = {
            "part": "evolution",
            "regime": p["regime"],
            "budget": p["budget"],
            "lineage": p["lineage"],
            "settings": settings.to_json(),
            "seed": task.seed,
            "mean_fitness": [sum(r.fitness for r in g) / len(g) for g in run.generations],
        }
        return summary, [r.to_json() for r in run.robots()]
    raise ValueError(f"lamarck task {task.task_id}: unknown part {p['part']!r}")
