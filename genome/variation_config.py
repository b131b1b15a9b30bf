"""Settings of the variation operators (thesis Table 3.1) and the result they hand back."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genome.genome import Genome
from genome.parts import PartType
from genome.validation import DEFAULT_LIMITS, Limits

# The thesis's body space: core, fixed brick, active hinge (§3.3, §5.6).
THESIS_PART_TYPES = (PartType.CORE, PartType.FIXED_BRICK, PartType.ACTIVE_HINGE)


@dataclass(frozen=True)
class VariationConfig:
    """Probabilities and limits of random bodies, crossover and mutation.

    The p_* subtree and neural values, mu_parts and sigma_parts are Table 3.1. Each subtree
    and neural operator fires at most once per child with its probability. Parameter
    mutation (not in Table 3.1) gives each parametric-joint parameter, with probability
    p_mutate_parameter, Gaussian noise of sigma_parameter times its range, clipped to the
    range; orientation mutation turns each non-root part by 1-3 quarter turns with
    p_mutate_orientation (0 by default: the thesis does not mutate orientations).
    p_add_part None adds random parts as the thesis does (expected parts removed by subtree
    removal minus expected parts added by duplication); a number is a fixed probability of
    adding one part. part_types are the types random parts are drawn from; the core is only
    ever the root. max_tries bounds the geometry checks of one crossover and the growth
    rounds of one random body.
    """

    p_remove_subtree: float = 0.05
    p_duplicate_subtree: float = 0.1
    p_swap_subtree: float = 0.05
    p_remove_hidden_neuron: float = 0.05
    p_remove_neural_connection: float = 0.05
    p_mutate_parameter: float = 0.05
    sigma_parameter: float = 0.1
    p_mutate_orientation: float = 0.0
    p_add_part: float | None = None
    mu_parts: float = 12.0
    sigma_parts: float = 5.0
    part_types: tuple[PartType, ...] = THESIS_PART_TYPES
    limits: Limits = DEFAULT_LIMITS
    max_tries: int = 20
    new_part_colour: str | None = None
    child_core_colour: str | None = "WHITE"

    def __post_init__(self) -> None:
        for name in (
            "p_remove_subtree",
            "p_duplicate_subtree",
            "p_swap_subtree",
            "p_remove_hidden_neuron",
            "p_remove_neural_connection",
            "p_mutate_parameter",
            "p_mutate_orientation",
        ):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"VariationConfig.{name} = {value} is not a probability")
        if self.p_add_part is not None and not 0.0 <= self.p_add_part <= 1.0:
            raise ValueError(f"VariationConfig.p_add_part = {self.p_add_part} is not a probability")
        if self.sigma_parameter < 0 or self.sigma_parts < 0:
            raise ValueError("VariationConfig: sigma_parameter and sigma_parts must be >= 0")
        if not self.random_part_types():
            raise ValueError("VariationConfig.part_types needs at least one type besides the core")
        if self.max_tries < 1:
            raise ValueError(f"VariationConfig.max_tries = {self.max_tries} must be >= 1")

    def random_part_types(self) -> tuple[PartType, ...]:
        """The types a random non-root part is drawn from, in catalogue order."""
        chosen = set(self.part_types)
        return tuple(t for t in PartType if t in chosen and t is not PartType.CORE)


DEFAULT_VARIATION = VariationConfig()


@dataclass(frozen=True)
class VariationResult:
    """A child genome, or None and the plain reason why no viable child exists."""

    child: Genome | None
    reason: str
    operations: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """Whether a child was made."""
        return self.child is not None


def seeded(rng: np.random.Generator | int) -> tuple[int, np.random.Generator]:
    """A seed and a generator made from it: drawn from rng, or rng itself when it is a seed.

    The seed goes into the child's lineage, so the same parents and seed give the same child.
    """
    if isinstance(rng, np.random.Generator):
        seed = int(rng.integers(0, 2**63 - 1))
    else:
        seed = int(rng)
        if seed < 0:
            raise ValueError(f"seed {seed} must be >= 0")
    return seed, np.random.default_rng(seed)
