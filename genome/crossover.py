"""Subtree crossover (thesis §3.4.2): a copy of parent A with one non-root subtree replaced by
a subtree of parent B, such that the child keeps the restrictions of Table 3.1."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genome.body import Body
from genome.genome import Genome, RoboGenBrain
from genome.geometry import intersections
from genome.neural_edits import carried, drop_parts, hidden_per_part, merged
from genome.offspring import offspring
from genome.subtrees import IdAllocator, Subtree, relabel, subtree_ids, subtrees
from genome.validation import Limits, structural_errors
from genome.variation_config import DEFAULT_VARIATION, VariationConfig, VariationResult, seeded


@dataclass(frozen=True)
class Crossed:
    """The body and brain made by one crossover, and what was exchanged."""

    body: Body
    brain: RoboGenBrain | None
    operation: str


def _fitting_pairs(sa: list[Subtree], sb: list[Subtree], limits: Limits) -> np.ndarray:
    """Boolean matrix: replacing A's non-root subtree i by B's non-root subtree j keeps the
    count limits."""
    total = np.array(sa[0].tally)
    ta = np.array([s.tally for s in sa[1:]])
    tb = np.array([s.tally for s in sb[1:]])
    t = total - ta[:, None, :] + tb[None, :, :]
    return np.asarray(
        (t[..., 0] >= limits.min_parts)
        & (t[..., 0] <= limits.max_parts)
        & (t[..., 1] <= limits.max_inputs)
        & (t[..., 2] <= limits.max_outputs)
        & (t[..., 3] <= limits.servo_channels)
        & (t[..., 4] <= limits.max_hidden)
    )


def cross_bodies(
    a: Genome, b: Genome, rng: np.random.Generator, config: VariationConfig
) -> Crossed | str:
    """The crossover body and brain, or the reason no viable child exists.

    As in the thesis, a random crossover point is drawn in A and a random subtree of B that
    fits there; when B's candidate makes the child self-intersect, the next one is tried, then
    the next point of A, until config.max_tries geometry checks have failed. Ids of B's parts
    stay when free in the child, else they get fresh ones (type letter + next number).
    """
    sa = subtrees(a.body, hidden_per_part(a.robogen_brain))
    sb = subtrees(b.body, hidden_per_part(b.robogen_brain))
    if len(sa) < 2:
        return "parent A has nothing but its core to replace"
    if len(sb) < 2:
        return "parent B has nothing but its core to give"
    fitting = _fitting_pairs(sa, sb, config.limits)
    if not fitting.any():
        return (
            "no subtree of B can replace a subtree of A within the limits "
            f"({config.limits.min_parts}..{config.limits.max_parts} parts, inputs, outputs, "
            "servos, hidden neurons)"
        )
    a_ids = [p.id for p in a.body.parts()]
    tried = 0
    for i in rng.permutation(len(sa) - 1):
        candidates = np.flatnonzero(fitting[i])
        if not len(candidates):
            continue
        point = sa[int(i) + 1]
        gone = set(subtree_ids(point.part))
        for j in rng.permutation(candidates):
            donor = sb[int(j) + 1]
            ids = IdAllocator(pid for pid in a_ids if pid not in gone)
            moved, mapping = relabel(donor.part, ids, keep_free=True)
            body = a.body.replace_at(point.path, moved)
            # Only a parent's own flaw can break the tree here; check before any geometry.
            errors = structural_errors(body)
            if errors:
                return f"a parent is not valid: {errors[0]}"
            tried += 1
            if not intersections(body):
                return Crossed(
                    body, _child_brain(a, b, gone, mapping), _describe(point, donor, mapping)
                )
            if tried >= config.max_tries:
                return (
                    f"no viable child: the {tried} replacements tried all make the body "
                    "intersect itself"
                )
    return f"no viable child: all {tried} replacements within the limits intersect"


def _child_brain(
    a: Genome, b: Genome, gone: set[str], mapping: dict[str, str]
) -> RoboGenBrain | None:
    kept = drop_parts(a.robogen_brain, gone) if a.robogen_brain is not None else None
    given = carried(b.robogen_brain, mapping) if b.robogen_brain is not None else None
    return merged(kept, given)


def _describe(point: Subtree, donor: Subtree, mapping: dict[str, str]) -> str:
    renamed = [f"{old}->{new}" for old, new in mapping.items() if old != new]
    note = f"; renamed {', '.join(renamed)}" if renamed else ""
    return (
        f"crossover: A.{point.part.id} <- B.{donor.part.id} "
        f"({point.tally.parts} -> {donor.tally.parts} parts{note})"
    )


def crossover(
    a: Genome,
    b: Genome,
    rng: np.random.Generator | int,
    config: VariationConfig = DEFAULT_VARIATION,
    child_name: str | None = None,
) -> VariationResult:
    """Crossover only (no mutation): the child, or None and the reason."""
    seed, gen = seeded(rng)
    crossed = cross_bodies(a, b, gen, config)
    if isinstance(crossed, str):
        return VariationResult(None, crossed, ())
    ops = (crossed.operation,)
    child = offspring(crossed.body, crossed.brain, (a, b), seed, ops, config, child_name)
    return VariationResult(child, "ok", ops)
