"""The ask/tell interface every learner implements (the robot's runtime and the twin drive it)."""

from __future__ import annotations

from typing import Any, Protocol


class Learner(Protocol):
    """Proposes policies and learns from their fitness; its whole state is JSON.

    Contract: `ask()` returns the policy to evaluate next (a JSON-compatible brain genome, the
    same thing `Genome.brain` stores); calling `ask()` again before `tell()` returns the same
    policy. `tell(fitness)` reports that policy's fitness (None = invalid evaluation: the
    learner discards it and proposes again). `state()` -> JSON object; `from_state()` restores
    it so that the continued run proposes exactly what an uninterrupted run would.
    """

    def ask(self) -> dict[str, Any]:
        """The policy to evaluate next."""
        ...

    def tell(self, fitness: float | None) -> None:
        """Fitness of the policy last returned by ask() (None when the evaluation was invalid)."""
        ...

    def best(self) -> tuple[dict[str, Any], float] | None:
        """The best policy seen so far and its fitness."""
        ...

    def state(self) -> dict[str, Any]:
        """Everything needed to resume, as a JSON-compatible object."""
        ...
