"""Fixed open-loop controllers for the ch. 3 study: one RoboGen oscillator per active hinge.

The thesis evolved RoboGen neural networks with the body; here each active hinge carries
an "Oscillator" param entry in the genome's RoboGen brain section, (period s, phase in
cycles, gain), so crossover carries a hinge's oscillator with its subtree (and renames it
with the part). Hinge angle = gain * hinge range * sin(2 pi (t / period + phase)).
After reproduction every value is mutated with probability `mutation_p` by Gaussian noise of
`mutation_sigma` times its range (clipped); hinges without an oscillator (new random parts,
duplicated subtrees) get fresh random values.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genome.genome import Genome, RoboGenBrain
from genome.parts import HINGE_RANGE_RAD

OSCILLATOR = "Oscillator"
PHASE_RANGE = (0.0, 1.0)
GAIN_RANGE = (0.0, 1.0)


@dataclass(frozen=True)
class GaitGenes:
    """Value ranges and mutation of the oscillators."""

    period_min_s: float = 0.5
    period_max_s: float = 2.0
    mutation_p: float = 0.2
    mutation_sigma: float = 0.1

    def ranges(self) -> tuple[tuple[float, float], ...]:
        """(low, high) of period, phase and gain."""
        return ((self.period_min_s, self.period_max_s), PHASE_RANGE, GAIN_RANGE)

    def random_values(self, rng: np.random.Generator) -> tuple[float, float, float]:
        """A fresh oscillator."""
        low, high = np.array(self.ranges()).T
        values = rng.uniform(low, high)
        return (float(values[0]), float(values[1]), float(values[2]))

    def mutated(self, values: tuple[float, ...], rng: np.random.Generator) -> tuple[float, ...]:
        """Each value changed with probability mutation_p (Gaussian, clipped to its range)."""
        out = []
        for value, (low, high) in zip(values, self.ranges(), strict=True):
            if rng.random() < self.mutation_p:
                value = float(
                    np.clip(value + rng.normal(0.0, self.mutation_sigma * (high - low)), low, high)
                )
            out.append(value)
        return tuple(out)


def oscillators(genome: Genome) -> dict[str, tuple[float, ...]]:
    """Part id -> (period, phase, gain) of the genome's oscillator entries (first one wins)."""
    found: dict[str, tuple[float, ...]] = {}
    brain = genome.robogen_brain
    if brain is not None:
        for part_id, _, kind, values in brain.params:
            if kind == OSCILLATOR and len(values) == 3 and part_id not in found:
                found[part_id] = tuple(values)
    return found


def with_gait(genome: Genome, genes: GaitGenes, rng: np.random.Generator, mutate: bool) -> Genome:
    """The genome with exactly one oscillator per active hinge (inherited, mutated or new)."""
    old = oscillators(genome)
    params: list[tuple[str, int, str | None, tuple[float, ...]]] = []
    for hinge in genome.body.active_hinges():
        values = old.get(hinge.id)
        if values is None:
            values = genes.random_values(rng)
        elif mutate:
            values = genes.mutated(values, rng)
        params.append((hinge.id, 0, OSCILLATOR, values))
    brain = genome.robogen_brain if genome.robogen_brain is not None else RoboGenBrain()
    others = tuple(p for p in brain.params if p[2] != OSCILLATOR)
    new_brain = dataclasses.replace(brain, params=others + tuple(params))
    return dataclasses.replace(genome, robogen_brain=new_brain)


class OscillatorGait:
    """Plays a genome's oscillators (hinge channel order); time 0 = birth."""

    def __init__(self, genome: Genome) -> None:
        table = oscillators(genome)
        values = np.array([table[h.id] for h in genome.body.active_hinges()], dtype=np.float64)
        values = values.reshape(-1, 3)
        self.frequency: NDArray[np.float64] = 1.0 / values[:, 0]
        self.phase: NDArray[np.float64] = values[:, 1]
        self.amplitude: NDArray[np.float64] = values[:, 2] * HINGE_RANGE_RAD

    @property
    def hinge_count(self) -> int:
        """Hinges driven."""
        return int(self.phase.size)

    def targets(self, age_s: float) -> list[float]:
        """Hinge angles (rad) at this age."""
        angles = self.amplitude * np.sin(2.0 * math.pi * (age_s * self.frequency + self.phase))
        result: list[float] = angles.tolist()
        return result
