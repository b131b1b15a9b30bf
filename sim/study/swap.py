"""Study `swap` (thesis ch. 7): the body-brain swap of N robots, f_ij = body i with brain j.

A robot is a body and a CPPN brain. A CPPN writes a CPG for any body (`cpg_from_cppn` queries
it at that body's hinge coordinates), so the brain of robot j moves to body i as it is, as in
§7.3 ("the CPPN of robot A can be inserted into robot B and induce a controller (a CPG) that
fits the morphology of robot B"). Robots come from a source per group:
- `random` (group 1): random valid bodies (genome.variation, Table 3.1), each with the best
  CPPN that HyperNEAT found on it (`cpg_trials.learn_cpg`, speed as fitness, §7.4);
- `evolved` (group 2): the best robots of Lamarckian evolution runs (lineages) of
  `sim.study.evolution` (the `lamarck` study's evolution with lifetime learning).
Two stages: the source tasks (one per random robot, one per lineage) and, once a group's are
all finished, one follow-up task per body i that plays every brain j on it in a fresh trial
(f_ii too, not the learning's number). Trials are deterministic functions of (body, brain,
settings), so every pairing is played once. The report builds F, Delta, D, their standard
deviations (Table 7.1), the heat maps (Figure 7.5) and tree edit distances (Figure 7.6).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from firmware.brains.cppn import CPPN
from firmware.learning.hyperneat import HyperNEAT, HyperNEATSettings
from genome.formats import format_genome, parse_text
from genome.genome import Genome
from genome.variation import random_genome
from sim.study.config import ScaleTable, StudyConfigError, task_seed
from sim.study.cpg_trials import (
    Fitness,
    TrialSettings,
    cpg_trial,
    learn_cpg,
    online_fitness,
    speed_fitness,
)
from sim.study.tasks import Task, TaskResult

STUDY = "swap"
GROUPS = ("random", "evolved")
FITNESS: dict[str, Fitness] = {"speed": speed_fitness, "online": online_fitness}
KEYS = (
    "groups",
    "robots",
    "seed",
    "evaluation_s",
    "settle_s",
    "fitness",
    "learning_evaluations",
    "min_hinges",
    "hyperneat",
    "evolution",
)
MAX_BODY_DRAWS = 1000


def parse_params(table: ScaleTable) -> dict[str, Any]:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    groups = list(table.strings("groups", GROUPS))
    if len(set(groups)) != len(groups):
        raise StudyConfigError(f"{table.where}.groups: a group is listed twice")
    fitness = str(table.get("fitness", str, "speed"))
    if fitness not in FITNESS:
        raise StudyConfigError(f"{table.where}.fitness: {fitness!r} is not one of speed, online")
    hyperneat = dict(table.get("hyperneat", dict, {"population_size": 10}))
    try:
        HyperNEATSettings.from_json(hyperneat, "hyperneat")
    except ValueError as error:
        raise StudyConfigError(f"{table.where}.{error}") from None
    params: dict[str, Any] = {
        "groups": groups,
        "robots": table.count("robots", low=2),
        "seed": int(table.get("seed", int)),
        "evaluation_s": table.positive("evaluation_s"),
        "settle_s": float(table.get("settle_s", (int, float), 1.0)),
        "fitness": fitness,
        "learning_evaluations": table.count("learning_evaluations"),
        "min_hinges": table.count("min_hinges", 1),
        "hyperneat": hyperneat,
    }
    if params["settle_s"] < 0.0:
        raise StudyConfigError(f"{table.where}.settle_s: must be >= 0")
    if "evolved" in groups:
        params["evolution"] = parse_evolution(table)
    elif "evolution" in table.values:
        raise StudyConfigError(f"{table.where}.evolution: only used with the 'evolved' group")
    return params


def parse_evolution(table: ScaleTable) -> dict[str, Any]:
    """The `evolution` table of the `evolved` group (checked by the evolution module)."""
    raise StudyConfigError(
        f"{table.where}.groups: 'evolved' (group 2) needs a Lamarckian evolution that returns "
        "its robots (body genome, best CPPN, fitness); sim.study.evolution does not offer one "
        "yet, so run the 'random' group only"
    )


# --- genomes and robots as JSON ---------------------------------------------------------


def genome_text(genome: Genome) -> str:
    """A genome as canonical JSON text (how bodies travel in task params and summaries)."""
    return format_genome(genome, "json")


def genome_from_text(text: str, where: str) -> Genome:
    """The genome of `genome_text`."""
    return parse_text(text, "json", where).genome


def trial_settings(params: dict[str, Any]) -> TrialSettings:
    """The trial every learning evaluation and every pairing uses."""
    return TrialSettings(evaluation_s=params["evaluation_s"], settle_s=params["settle_s"])


# --- stage 1: the robots of each group ---------------------------------------------------


def source_task_ids(params: dict[str, Any], group: str) -> list[str]:
    """The tasks that make a group's robots."""
    if group == "random":
        return [f"random/robot{k}" for k in range(params["robots"])]
    raise ValueError(f"swap: no source for group {group!r}")


def _common(params: dict[str, Any]) -> dict[str, Any]:
    keys = ("evaluation_s", "settle_s", "fitness", "learning_evaluations", "min_hinges")
    return {k: params[k] for k in keys} | {"hyperneat": params["hyperneat"]}


def make_tasks(params: dict[str, Any]) -> list[Task]:
    """Stage 1: one task per random robot (and per lineage of the evolved group)."""
    tasks = []
    for group in params["groups"]:
        for index, task_id in enumerate(source_task_ids(params, group)):
            task_params = {**_common(params), "phase": "learn", "group": group, "index": index}
            tasks.append(Task(STUDY, task_id, task_seed(params["seed"], task_id), task_params))
    return tasks


def group_robots(
    params: dict[str, Any], results: dict[str, TaskResult], group: str
) -> list[dict[str, Any]] | None:
    """A group's robots ({label, genome, cppn, fitness}), or None while its sources run."""
    ids = source_task_ids(params, group)
    if not all(i in results for i in ids):
        return None
    if group == "random":
        return [results[i].summary["robot"] for i in ids]
    raise ValueError(f"swap: no source for group {group!r}")


def random_body_genome(rng: np.random.Generator, min_hinges: int, name: str) -> tuple[Genome, int]:
    """A random valid body with at least `min_hinges` active hinges, and how many were drawn."""
    for draw in range(1, MAX_BODY_DRAWS + 1):
        genome = random_genome(rng, name=name)
        if len(genome.body.active_hinges()) >= min_hinges:
            return genome, draw
    raise ValueError(f"swap: no random body with {min_hinges} hinges in {MAX_BODY_DRAWS} draws")


def learn_robot(task: Task) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Group 1, robot k: a random body and the best CPPN HyperNEAT finds on it."""
    p = task.params
    rng = np.random.default_rng(task.seed)
    label = str(p["index"] + 1)
    genome, draws = random_body_genome(rng, p["min_hinges"], f"random-{label}")
    learner = HyperNEAT(rng, HyperNEATSettings.from_json(p["hyperneat"], "hyperneat"))
    run = learn_cpg(
        genome.body, learner, p["learning_evaluations"], FITNESS[p["fitness"]], trial_settings(p)
    )
    if run.best_cppn is None:
        raise ValueError(f"swap {task.task_id}: learning made no evaluation")
    best_at = next(r["evaluation"] for r in run.records if r["fitness"] >= run.best_fitness)
    robot = {
        "label": label,
        "genome": genome_text(genome),
        "cppn": run.best_cppn,
        "fitness": run.best_fitness,
    }
    summary = {
        "group": p["group"],
        "index": p["index"],
        "robot": robot,
        "parts": len(genome.body),
        "hinges": len(genome.body.active_hinges()),
        "body_draws": draws,
        "invalid": run.invalid,
        "best_evaluation": best_at,
    }
    return summary, run.records


# --- stage 2: the swap matrix, one task per body -----------------------------------------


def matrix_task_id(group: str, body: int) -> str:
    """`random/body0`: body 0 of the group with every brain."""
    return f"{group}/body{body}"


def followup_tasks(params: dict[str, Any], results: dict[str, TaskResult]) -> list[Task]:
    """Stage 2 of every group whose robots are all made: one task per body (its matrix row)."""
    tasks = []
    for group in params["groups"]:
        robots = group_robots(params, results, group)
        if robots is None:
            continue
        brains = [r["cppn"] for r in robots]
        for row, robot in enumerate(robots):
            task_id = matrix_task_id(group, row)
            task_params = {
                **_common(params),
                "phase": "row",
                "group": group,
                "row": row,
                "label": robot["label"],
                "genome": robot["genome"],
                "brains": brains,
            }
            tasks.append(Task(STUDY, task_id, task_seed(params["seed"], task_id), task_params))
    return tasks


def evaluate_row(task: Task) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """f_ij for body i = this task's body and every brain j, each in a fresh trial."""
    p = task.params
    genome = genome_from_text(p["genome"], f"{task.task_id}.genome")
    fitness, settings = FITNESS[p["fitness"]], trial_settings(p)
    values, records = [], []
    for column, data in enumerate(p["brains"]):
        cppn = CPPN.from_json(data, f"{task.task_id}.brains[{column}]")
        trajectory = cpg_trial(genome.body, cppn, settings)
        value = fitness(trajectory)
        invalid = value is None or not math.isfinite(value)
        score = 0.0 if invalid or value is None else value
        values.append(score)
        records.append(
            {
                "body": p["row"],
                "brain": column,
                "fitness": score,
                "speed_m_s": trajectory.speed_m_s,
                "distance_m": trajectory.distance_m,
                "path_m": trajectory.path_m,
                "invalid": invalid,
                "error": trajectory.error,
            }
        )
    summary = {
        "group": p["group"],
        "row": p["row"],
        "label": p["label"],
        "fitness": values,
        "invalid": sum(r["invalid"] for r in records),
    }
    return summary, records


def run_task(task: Task) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """A stage-1 source task or a stage-2 matrix row."""
    phase = task.params["phase"]
    if phase == "learn":
        return learn_robot(task)
    if phase == "row":
        return evaluate_row(task)
    raise ValueError(f"swap {task.task_id}: unknown phase {phase!r}")


def write_report(
    params: dict[str, Any], results: dict[str, TaskResult], out: Path, command: str
) -> Path:
    """Tables and figures (see swap_report)."""
    from sim.study.swap_report import write_swap_report

    return write_swap_report(params, results, out, command)
