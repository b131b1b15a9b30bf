"""Offspring learning with and without inherited CPPNs (thesis §8.2.3, §8.3.2-8.3.3, Fig. 8.3,
8.5, 8.6, Table 8.2).

The family: the ancestors (hand-designed zoo robots) are generation 1; each later generation
has `per_generation` offspring, each the crossover + mutation of two distinct robots of the
previous generation picked at random (no selection, §8.2), and a "non-parent": a robot of the
previous generation that is not one of its parents (the thesis's "remaining morphology of the
previous generation"), picked at random when there are several. The family's bodies depend on
the study seed only, so every replicate run learns on the same bodies (Fig. 8.3).

One replicate run: the ancestors learn from random CPPNs (HyperNEAT, CPPN -> CPG); every
offspring then learns once per seeding scheme:

- `initial`: random minimal CPPNs (the non-Lamarckian baseline);
- `non-parent`: the best CPPNs the non-parent learned (a control for inheriting from any robot);
- `5+5`: the best 5 learned CPPNs of each parent;
- `3+3+4`: the best 3 of each parent and 4 random ones.

What an offspring passes on to the next generation (as parent or non-parent) is its 5+5
learner, so the chain is Lamarckian throughout. Per learning the run records the best-so-far
speed and the parental retention of the best CPPN so far (`seeding.parental_retention`) after
every evaluation, and the plausibility figures (sim.twin.plausibility) of its best trial.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from firmware.brains.cppn import CPPN, GeneSet
from firmware.learning.hyperneat import HyperNEAT
from firmware.learning.hyperneat_settings import HyperNEATSettings
from firmware.learning.seeding import parental_retention, seed_learner
from genome.formats import read_genome
from genome.genome import Genome
from genome.validation import Limits
from genome.variation import VariationConfig, reproduce
from sim.study.config import task_seed
from sim.study.cpg_trials import TrialSettings, learn_cpg, plausibility_fields, speed_fitness
from sim.study.evolution import inherited_cppns

OFFSPRING_SCHEMES: tuple[str, ...] = ("initial", "non-parent", "5+5", "3+3+4")
CHAIN_SCHEME = "5+5"
# Offspring of the large zoo robots may exceed Table 3.1: ch. 10's 50 parts, the hat's 16 servos.
FAMILY_LIMITS = Limits(max_parts=50, max_outputs=16)
MAX_ATTEMPTS = 100


@dataclass(frozen=True)
class Member:
    """A robot of the family: id, genome, parents and non-parent (ids; empty for ancestors)."""

    id: str
    generation: int
    genome: Genome
    parents: tuple[str, ...] = ()
    non_parent: str | None = None

    def to_json(self) -> dict[str, Any]:
        """Summary fields (no genome)."""
        body = self.genome.body
        return {
            "id": self.id,
            "generation": self.generation,
            "parents": list(self.parents),
            "non_parent": self.non_parent,
            "parts": len(body),
            "hinges": len(body.active_hinges()),
        }


def family(
    ancestors: Sequence[str], generations: int, per_generation: int, seed: int
) -> list[list[Member]]:
    """Generation 1 (the ancestors, by zoo name) and `generations` generations of offspring."""
    # A non-parent needs a third robot in the previous generation.
    if len(ancestors) < 3 or per_generation < 1 or (generations > 1 and per_generation < 3):
        raise ValueError(
            "offspring family: needs >= 3 ancestors, and >= 3 offspring a generation when a "
            "generation of offspring has offspring"
        )
    if generations < 1:
        raise ValueError("offspring family: needs >= 1 generation of offspring")
    config = VariationConfig(limits=FAMILY_LIMITS)
    tree = [[Member(name, 1, read_genome(name)) for name in ancestors]]
    for generation in range(2, generations + 2):
        previous = tree[-1]
        rng = np.random.default_rng(task_seed(seed, f"family/gen{generation}"))
        born: list[Member] = []
        for index in range(per_generation):
            name = f"gen{generation}-{index}"
            for attempt in range(MAX_ATTEMPTS):
                a, b = (int(i) for i in rng.choice(len(previous), size=2, replace=False))
                result = reproduce(
                    previous[a].genome,
                    previous[b].genome,
                    task_seed(seed, f"family/{name}/try{attempt}"),
                    config,
                    child_name=name,
                )
                if result.child is not None and result.child.body.active_hinges():
                    others = [i for i in range(len(previous)) if i not in (a, b)]
                    other = previous[others[int(rng.integers(len(others)))]]
                    parents = (previous[a].id, previous[b].id)
                    born.append(Member(name, generation, result.child, parents, other.id))
                    break
            else:
                raise ValueError(
                    f"offspring family: no viable child {name} in {MAX_ATTEMPTS} tries"
                )
        tree.append(born)
    return tree


def _seeded(
    scheme: str,
    member: Member,
    learners: dict[str, HyperNEAT],
    seed: int,
    settings: HyperNEATSettings,
) -> HyperNEAT:
    """The offspring's learner under a seeding scheme."""
    size = settings.population_size
    if scheme == "initial":
        return HyperNEAT(seed, settings)
    if scheme == "non-parent":
        if member.non_parent is None:
            raise ValueError(f"offspring {member.id}: no non-parent")
        chosen = inherited_cppns(learners[member.non_parent], "lamarckian", size)[:size]
        return HyperNEAT(seed, settings, initial=chosen, parental=GeneSet.of(chosen))
    if scheme in ("5+5", "3+3+4"):
        a, b = (learners[p] for p in member.parents)
        need = 5 if scheme == "5+5" else 3
        return seed_learner(
            inherited_cppns(a, "lamarckian", need),
            inherited_cppns(b, "lamarckian", need),
            seed,
            "5+5" if scheme == "5+5" else "3+3+4",
            settings,
        )
    raise ValueError(f"offspring scheme {scheme!r} is not one of {', '.join(OFFSPRING_SCHEMES)}")


def learn_with_retention(
    member: Member, scheme: str, learner: HyperNEAT, evaluations: int, trial: TrialSettings
) -> dict[str, Any]:
    """Learn one evaluation at a time; the record with best-so-far and retention curves and the
    plausibility figures of the best trial."""
    body = member.genome.body
    parental = learner.parental
    best = -math.inf
    figures = plausibility_fields(None)
    retention: float | None = None
    best_curve: list[float] = []
    retention_curve: list[float | None] = []
    invalid = 0
    for _ in range(evaluations):
        step = learn_cpg(body, learner, 1, speed_fitness, trial)
        invalid += step.invalid
        if step.best_fitness > best:
            best = step.best_fitness
            if step.best_trajectory is not None:
                figures = step.best_trajectory.plausibility_fields()
            if parental is not None and step.best_cppn is not None:
                retention = parental_retention(CPPN.from_json(step.best_cppn), parental)
        best_curve.append(float(best))
        retention_curve.append(retention)
    return {
        "kind": "offspring",
        "robot": member.id,
        "generation": member.generation,
        "scheme": scheme,
        "best_m_s": best_curve,
        "retention": retention_curve,
        "fitness": float(best),
        "invalid": invalid,
        **figures,
    }


def run_family(
    members: Sequence[Sequence[Member]],
    schemes: Sequence[str],
    evaluations: int,
    trial: TrialSettings,
    settings: HyperNEATSettings,
    seed: int,
) -> list[dict[str, Any]]:
    """One replicate run over the family; one record per ancestor and per offspring x scheme."""
    if CHAIN_SCHEME not in schemes:
        raise ValueError(f"offspring schemes: {CHAIN_SCHEME} is needed (it carries the chain)")
    learners: dict[str, HyperNEAT] = {}
    records: list[dict[str, Any]] = []
    for member in members[0]:
        learner = HyperNEAT(task_seed(seed, f"{member.id}/ancestor"), settings)
        record = learn_with_retention(member, "ancestor", learner, evaluations, trial)
        records.append({**record, "kind": "ancestor"})
        learners[member.id] = learner
    for generation in members[1:]:
        born: dict[str, HyperNEAT] = {}
        for member in generation:
            for scheme in schemes:
                learner = _seeded(
                    scheme, member, learners, task_seed(seed, f"{member.id}/{scheme}"), settings
                )
                records.append(learn_with_retention(member, scheme, learner, evaluations, trial))
                if scheme == CHAIN_SCHEME:
                    born[member.id] = learner
        learners.update(born)
    return records
