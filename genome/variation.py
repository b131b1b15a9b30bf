"""Variation of genomes (thesis §3.4.2, Table 3.1): random bodies, subtree crossover and
mutation. Every child is valid under config.limits, or there is no child and a reason.

Randomness: each call takes a numpy Generator or a seed. A Generator gives up one seed
which drives everything else and is written into the child's lineage, so
reproduce(a, b, lineage.seed) makes the same child again.

Heredity: parts keep their colours (and their ids when free), so a child's listing shows which
parent each part came from; new random parts get config.new_part_colour and the child's core
config.child_core_colour (WHITE, as the robot baby of Listing 5.3).
"""

from __future__ import annotations

import numpy as np

from genome.crossover import cross_bodies, crossover
from genome.genome import Genome, Lineage
from genome.mutation import Workpiece, apply_mutations
from genome.offspring import offspring
from genome.random_body import random_body
from genome.validation import body_errors
from genome.variation_config import DEFAULT_VARIATION, VariationConfig, VariationResult, seeded

__all__ = [
    "DEFAULT_VARIATION",
    "VariationConfig",
    "VariationResult",
    "crossover",
    "mutate",
    "random_body",
    "random_genome",
    "reproduce",
]


def random_genome(
    rng: np.random.Generator | int,
    config: VariationConfig = DEFAULT_VARIATION,
    name: str | None = None,
    target_parts: int | None = None,
) -> Genome:
    """A genome with a random body (see random_body); its lineage holds the seed."""
    seed, gen = seeded(rng)
    body = random_body(gen, config, target_parts)
    return Genome(body=body, name=name, lineage=Lineage(seed=seed, operations=("random_body",)))


def reproduce(
    a: Genome,
    b: Genome,
    rng: np.random.Generator | int,
    config: VariationConfig = DEFAULT_VARIATION,
    child_name: str | None = None,
) -> VariationResult:
    """Crossover of a and b, then the mutations, in the thesis's order."""
    seed, gen = seeded(rng)
    crossed = cross_bodies(a, b, gen, config)
    if isinstance(crossed, str):
        return VariationResult(None, crossed, ())
    work = Workpiece(crossed.body, crossed.brain, [crossed.operation])
    apply_mutations(work, gen, config)
    ops = tuple(work.operations)
    child = offspring(work.body, work.brain, (a, b), seed, ops, config, child_name)
    return VariationResult(child, "ok", ops)


def mutate(
    genome: Genome,
    rng: np.random.Generator | int,
    config: VariationConfig = DEFAULT_VARIATION,
    child_name: str | None = None,
) -> VariationResult:
    """Asexual reproduction: the mutations alone, on a valid parent."""
    errors = body_errors(genome.body, config.limits)
    if errors:
        return VariationResult(None, f"the parent is not valid: {errors[0]}", ())
    work = Workpiece(genome.body, genome.robogen_brain)
    hidden = work.subtrees()[0].tally.hidden
    if hidden > config.limits.max_hidden:
        return VariationResult(
            None,
            f"the parent is not valid: {hidden} hidden neurons, more than "
            f"{config.limits.max_hidden}",
            (),
        )
    seed, gen = seeded(rng)
    apply_mutations(work, gen, config)
    ops = tuple(work.operations)
    child = offspring(work.body, work.brain, (genome,), seed, ops, config, child_name)
    return VariationResult(child, "ok", ops)
