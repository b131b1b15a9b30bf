"""The mutations of thesis §3.4.2 in the thesis's order: remove, duplicate and swap subtrees,
remove a hidden neuron and a neural connection, mutate parameters, then add random parts.

Each step that would break a restriction is skipped. Counts (parts, inputs, outputs, servos,
hidden neurons) are checked by arithmetic before any geometry; a self-intersection check runs
only after a step that moves or adds parts. Removing parts never needs one: the parts that
stay keep their poses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from genome.body import Body
from genome.genome import RoboGenBrain
from genome.geometry import intersections
from genome.neural_edits import (
    carried,
    describe_weight,
    drop_parts,
    hidden_per_part,
    merged,
    remove_connection,
    remove_hidden_neuron,
)
from genome.parts import spec
from genome.random_body import fitting_types, random_part
from genome.subtrees import (
    IdAllocator,
    Subtree,
    free_slots,
    relabel,
    related,
    subtree_ids,
    subtrees,
)
from genome.variation_config import VariationConfig


@dataclass
class Workpiece:
    """A child being varied: its body, RoboGen brain and the operations applied so far."""

    body: Body
    brain: RoboGenBrain | None
    operations: list[str] = field(default_factory=list)
    _subtrees: list[Subtree] | None = field(default=None, repr=False)

    def subtrees(self) -> list[Subtree]:
        """The body's subtrees with their counts (cached until the next change)."""
        if self._subtrees is None:
            self._subtrees = subtrees(self.body, hidden_per_part(self.brain))
        return self._subtrees

    def ids(self) -> IdAllocator:
        """An allocator of ids not used in the body."""
        return IdAllocator(p.id for p in self.body.parts())

    def change(self, body: Body, brain: RoboGenBrain | None, *operations: str) -> None:
        """Take a new body and brain and record what was done."""
        self.body, self.brain, self._subtrees = body, brain, None
        self.operations.extend(operations)


def _decide(rng: np.random.Generator, p: float) -> bool:
    return bool(rng.random() < p)


def _pick(rng: np.random.Generator, n: int) -> int:
    return int(rng.integers(n))


def _mean_parts(items: list[Subtree]) -> float:
    return sum(s.tally.parts for s in items) / len(items)


def _fits(body: Body) -> bool:
    return not intersections(body)


def remove_subtree_step(w: Workpiece, rng: np.random.Generator, config: VariationConfig) -> float:
    """Maybe remove a random subtree; returns the expected number of parts this step removes."""
    p = config.p_remove_subtree
    fire = _decide(rng, p)
    subs = w.subtrees()
    total = subs[0].tally
    removable = [s for s in subs[1:] if total.parts - s.tally.parts >= config.limits.min_parts]
    if not removable:
        return 0.0
    if fire:
        s = removable[_pick(rng, len(removable))]
        gone = subtree_ids(s.part)
        brain = drop_parts(w.brain, set(gone)) if w.brain is not None else None
        w.change(
            w.body.replace_at(s.path, None),
            brain,
            f"remove_subtree: {s.part.id} ({len(gone)} parts)",
        )
    return p * _mean_parts(removable)


def duplicate_subtree_step(
    w: Workpiece, rng: np.random.Generator, config: VariationConfig
) -> float:
    """Maybe copy a random subtree into a random free slot; returns the expected parts added."""
    p = config.p_duplicate_subtree
    fire = _decide(rng, p)
    subs = w.subtrees()
    total = subs[0].tally
    dupable = [s for s in subs[1:] if total.plus(s.tally).under_caps(config.limits)]
    if not dupable or not any(s.part.free_slots() for s in subs):
        return 0.0
    if fire:
        s = dupable[_pick(rng, len(dupable))]
        slots = free_slots(w.body)
        path, slot = slots[_pick(rng, len(slots))]
        copy, mapping = relabel(s.part, w.ids(), keep_free=False)
        body = w.body.replace_at((*path, slot), copy)
        if _fits(body):
            brain = merged(w.brain, carried(w.brain, mapping)) if w.brain is not None else None
            host = w.body.at(path).id
            w.change(
                body,
                brain,
                f"duplicate_subtree: {s.part.id} -> {host}[{slot}] as {copy.id} "
                f"({s.tally.parts} parts)",
            )
    return p * _mean_parts(dupable)


def swap_subtrees_step(w: Workpiece, rng: np.random.Generator, config: VariationConfig) -> None:
    """Maybe swap two random subtrees, neither inside the other."""
    if not _decide(rng, config.p_swap_subtree):
        return
    nodes = w.subtrees()[1:]
    if len(nodes) < 2:
        return
    s1 = nodes[_pick(rng, len(nodes))]
    others = [s for s in nodes if not related(s.path, s1.path)]
    if not others:
        return
    s2 = others[_pick(rng, len(others))]
    body = w.body.replace_at(s1.path, s2.part).replace_at(s2.path, s1.part)
    if _fits(body):
        w.change(body, w.brain, f"swap_subtree: {s1.part.id} <-> {s2.part.id}")


def remove_hidden_neuron_step(
    w: Workpiece, rng: np.random.Generator, config: VariationConfig
) -> None:
    """Maybe remove a random hidden neuron with its weights and params."""
    fire = _decide(rng, config.p_remove_hidden_neuron)
    if fire and w.brain is not None and w.brain.hidden:
        k = _pick(rng, len(w.brain.hidden))
        neuron = w.brain.hidden[k]
        w.change(
            w.body,
            remove_hidden_neuron(w.brain, k, w.body),
            f"remove_hidden_neuron: {neuron[1]} on {neuron[0]}",
        )


def remove_neural_connection_step(
    w: Workpiece, rng: np.random.Generator, config: VariationConfig
) -> None:
    """Maybe remove a random neural connection (weight)."""
    fire = _decide(rng, config.p_remove_neural_connection)
    if fire and w.brain is not None and w.brain.weights:
        k = _pick(rng, len(w.brain.weights))
        w.change(
            w.body,
            remove_connection(w.brain, k),
            f"remove_neural_connection: {describe_weight(w.brain.weights[k])}",
        )


def mutate_parameters_step(w: Workpiece, rng: np.random.Generator, config: VariationConfig) -> None:
    """Gaussian noise on parametric-joint parameters and, if enabled, new orientations.

    All changes of one child are checked together and kept or dropped together.
    """
    subs = w.subtrees()
    turn = rng.random(len(subs)) < config.p_mutate_orientation
    turn[0] = False  # the core stays as it is
    draws = rng.random(sum(len(s.part.params) for s in subs)) < config.p_mutate_parameter
    body = w.body
    notes: list[str] = []
    used = 0
    for k, s in enumerate(subs):
        n_params = len(s.part.params)
        hits, used = draws[used : used + n_params], used + n_params
        if not turn[k] and not hits.any():
            continue
        current = body.at(s.path)
        orientation, params = current.orientation, list(current.params)
        if turn[k]:
            orientation = (orientation + int(rng.integers(1, 4))) % 4
            notes.append(f"mutate_orientation: {s.part.id} {current.orientation} -> {orientation}")
        for i, ps in enumerate(spec(s.part.type).params[:n_params]):
            if hits[i]:
                old = params[i]
                noise = float(rng.normal(0.0, config.sigma_parameter * (ps.high - ps.low)))
                params[i] = min(max(old + noise, ps.low), ps.high)
                notes.append(
                    f"mutate_parameter: {s.part.id} {ps.name} {old:.4g} -> {params[i]:.4g} "
                    f"{ps.unit}"
                )
        body = body.replace_at(
            s.path, replace(current, orientation=orientation, params=tuple(params))
        )
    if notes and _fits(body):
        w.change(body, w.brain, *notes)


def add_parts_step(
    w: Workpiece, rng: np.random.Generator, config: VariationConfig, expected: float
) -> None:
    """Add random parts on random free slots: on average `expected` of them (at most the room
    left), or one with probability config.p_add_part when that is set."""
    if config.p_add_part is not None:
        attempts, p = 1, config.p_add_part
    else:
        room = config.limits.max_parts - w.subtrees()[0].tally.parts
        expected = min(expected, float(room))
        if expected <= 0:
            return
        attempts = math.ceil(expected)
        p = expected / attempts
    for _ in range(attempts):
        if not _decide(rng, p):
            continue
        types = fitting_types(w.subtrees()[0].tally, config)
        slots = free_slots(w.body)
        if not types or not slots:
            continue
        path, slot = slots[_pick(rng, len(slots))]
        part = random_part(rng, types, w.ids(), config.new_part_colour)
        body = w.body.replace_at((*path, slot), part)
        if _fits(body):
            host = w.body.at(path).id
            w.change(body, w.brain, f"add_part: {part.id} ({part.type.value}) at {host}[{slot}]")


def apply_mutations(w: Workpiece, rng: np.random.Generator, config: VariationConfig) -> None:
    """Every mutation step, in the thesis's order."""
    removed = remove_subtree_step(w, rng, config)
    added = duplicate_subtree_step(w, rng, config)
    swap_subtrees_step(w, rng, config)
    remove_hidden_neuron_step(w, rng, config)
    remove_neural_connection_step(w, rng, config)
    mutate_parameters_step(w, rng, config)
    add_parts_step(w, rng, config, removed - added)
