"""Mate selection: what a robot tells fertile peers about itself, and whom it accepts.

The proof of concept accepted anyone (thesis §5.4.3); the thesis proposes selection on task
performance or genetic suitability, so a selector may also ask for a minimum fitness or a
maximum tree edit distance (morphological similarity, thesis §3.6) between the two bodies.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from genome.body import Body

SELECTIONS = ("anyone", "fitness", "similarity")


@dataclass(frozen=True)
class PeerInfo:
    """A fertile robot as its hellos describe it: marker id, name, best fitness, body."""

    robot: int
    name: str = ""
    fitness: float | None = None
    body: Body | None = field(default=None, compare=False)


MateSelector = Callable[[PeerInfo, PeerInfo], bool]
"""selector(me, candidate) -> whether I am willing to mate with candidate."""


def accept_anyone(me: PeerInfo, candidate: PeerInfo) -> bool:
    """The proof of concept's rule: any fertile robot will do."""
    return True


@dataclass(frozen=True)
class MinimumFitness:
    """Accept partners whose best fitness is at least `threshold` (unknown fitness: refuse)."""

    threshold: float

    def __call__(self, me: PeerInfo, candidate: PeerInfo) -> bool:
        """Whether candidate is fit enough."""
        return candidate.fitness is not None and candidate.fitness >= self.threshold


@dataclass(frozen=True)
class MaximumTreeDistance:
    """Accept partners whose body is within `distance` tree edits of mine (unknown: refuse)."""

    distance: int

    def __call__(self, me: PeerInfo, candidate: PeerInfo) -> bool:
        """Whether candidate's body is similar enough to mine."""
        if me.body is None or candidate.body is None:
            return False
        from genome.tree_distance import tree_edit_distance

        return tree_edit_distance(me.body, candidate.body) <= self.distance


def selector_for(kind: str, min_fitness: float = 0.0, max_distance: int = 10) -> MateSelector:
    """The selector a config names: anyone, fitness (>= min_fitness), similarity (<= edits)."""
    if kind == "anyone":
        return accept_anyone
    if kind == "fitness":
        return MinimumFitness(min_fitness)
    if kind == "similarity":
        return MaximumTreeDistance(max_distance)
    raise ValueError(f"mate selection {kind!r} is not one of {', '.join(SELECTIONS)}")
