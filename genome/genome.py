"""A whole genome: the body tree, an optional brain genome, and its lineage."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from genome.body import Body


@dataclass(frozen=True)
class RoboGenBrain:
    """The brain section of a RoboGen text file, kept so nothing is lost.

    hidden: (part id, neuron type) declarations (RoboGen attaches a hidden neuron to a part);
    weights: (source part, source io, target part, target io, weight); params: (part, io,
    neuron type, values), where type None is RoboGen's bias-only form (values = (bias,)) and
    e.g. "Oscillator" has values (period, phase, gain).
    """

    hidden: tuple[tuple[str, str], ...] = ()
    weights: tuple[tuple[str, int, str, int, float], ...] = ()
    params: tuple[tuple[str, int, str | None, tuple[float, ...]], ...] = ()

    def hidden_count(self) -> int:
        """Number of hidden neurons declared."""
        return len(self.hidden)


@dataclass(frozen=True)
class Lineage:
    """Where a genome came from: parents, the seed and the operators applied."""

    parents: tuple[str, ...] = ()
    seed: int | None = None
    operations: tuple[str, ...] = ()
    generation: int = 0


@dataclass(frozen=True)
class Genome:
    """Body plus optional brain genome (JSON data, e.g. spline points or a CPPN) and lineage."""

    body: Body
    name: str | None = None
    brain: dict[str, Any] | None = field(default=None, compare=True)
    robogen_brain: RoboGenBrain | None = None
    lineage: Lineage = Lineage()
