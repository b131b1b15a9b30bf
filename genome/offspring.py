"""The child genome a variation ends with: the core's colour and the lineage."""

from __future__ import annotations

from collections.abc import Sequence

from genome.body import Body
from genome.genome import Genome, Lineage, RoboGenBrain
from genome.subtrees import recolour_root
from genome.variation_config import VariationConfig


def parent_name(genome: Genome) -> str:
    """How a parent is named in its child's lineage."""
    return genome.name if genome.name is not None else "unnamed"


def offspring(
    body: Body,
    brain: RoboGenBrain | None,
    parents: Sequence[Genome],
    seed: int,
    operations: Sequence[str],
    config: VariationConfig,
    name: str | None,
) -> Genome:
    """The child genome; its JSON brain is empty because the learner starts it afresh."""
    return Genome(
        body=recolour_root(body, config.child_core_colour),
        name=name,
        brain=None,
        robogen_brain=brain,
        lineage=Lineage(
            parents=tuple(parent_name(p) for p in parents),
            seed=seed,
            operations=tuple(operations),
            generation=max(p.lineage.generation for p in parents) + 1,
        ),
    )
