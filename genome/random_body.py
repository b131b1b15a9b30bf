"""Random bodies (thesis Table 3.1: N(12, 5) parts) and random parts, always valid."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from genome.body import Body, Part
from genome.geometry import intersections
from genome.parts import PartType, spec
from genome.subtrees import IdAllocator, Tally, part_tally, relabel
from genome.variation_config import DEFAULT_VARIATION, VariationConfig


def fitting_types(tally: Tally, config: VariationConfig) -> list[PartType]:
    """The random part types one more of which keeps the upper limits."""
    return [
        t for t in config.random_part_types() if tally.plus(part_tally(t)).under_caps(config.limits)
    ]


def random_part(
    rng: np.random.Generator, types: list[PartType], ids: IdAllocator, colour: str | None
) -> Part:
    """A childless part of a random type (from types), orientation and uniform parameters,
    with a fresh id from ids."""
    part_type = types[int(rng.integers(len(types)))]
    orientation = int(rng.integers(4))
    params = tuple(float(rng.uniform(p.low, p.high)) for p in spec(part_type).params)
    return Part(ids.fresh(part_type), part_type, orientation, colour, params)


@dataclass
class _Node:
    """A part of a body being grown; mutable so growth and pruning are cheap."""

    part: Part
    born: int
    parent: _Node | None = None
    slot: int = 0
    children: dict[int, _Node] = field(default_factory=dict)

    def freeze(self) -> Part:
        p = self.part
        kids = tuple((s, self.children[s].freeze()) for s in sorted(self.children))
        return Part(p.id, p.type, p.orientation, p.colour, p.params, kids)

    def walk(self) -> list[_Node]:
        out = [self]
        for s in sorted(self.children):
            out.extend(self.children[s].walk())
        return out


def _target_size(rng: np.random.Generator, config: VariationConfig) -> int:
    limits = config.limits
    n = round(float(rng.normal(config.mu_parts, config.sigma_parts)))
    return min(max(n, limits.min_parts), limits.max_parts)


def random_body(
    rng: np.random.Generator | int,
    config: VariationConfig = DEFAULT_VARIATION,
    target_parts: int | None = None,
) -> Body:
    """A valid random body: a core grown by random parts on random free slots.

    The size is drawn from N(mu_parts, sigma_parts) clipped to the limits (or target_parts).
    Parts are added in rounds; after each round one geometry check finds the overlapping
    pairs and the later-grown part of each pair goes (with what grew on it), then growth
    resumes. Ids are renumbered depth-first at the end (E0, F0, I0, F1, ...).
    """
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    limits = config.limits
    if target_parts is None:
        n = _target_size(gen, config)
    elif not limits.min_parts <= target_parts <= limits.max_parts:
        raise ValueError(
            f"target_parts {target_parts} outside the limits {limits.min_parts}..{limits.max_parts}"
        )
    else:
        n = target_parts
    colour = config.new_part_colour
    ids = IdAllocator(())
    root = _Node(Part(ids.fresh(PartType.CORE), PartType.CORE, 0, colour), born=0)
    born = 1
    body = Body(root.freeze())
    for _ in range(config.max_tries):
        nodes = root.walk()
        tally = Tally()
        for node in nodes:
            tally = tally.plus(part_tally(node.part.type))
        free = [
            (node, s)
            for node in nodes
            for s in spec(node.part.type).child_slots
            if s not in node.children
        ]
        grew = False
        while len(nodes) < n and free:
            types = fitting_types(tally, config)
            if not types:
                break
            parent, slot = free.pop(int(gen.integers(len(free))))
            part = random_part(gen, types, ids, colour)
            child = _Node(part, born, parent, slot)
            born += 1
            parent.children[slot] = child
            nodes.append(child)
            tally = tally.plus(part_tally(part.type))
            free.extend((child, s) for s in spec(part.type).child_slots)
            grew = True
        body = Body(root.freeze())
        by_id = {node.part.id: node for node in nodes}
        pairs = intersections(body) if grew else []
        if not pairs:
            break
        for a, b in pairs:
            later = max(by_id[a], by_id[b], key=lambda node: node.born)
            if later.parent is not None and later.parent.children.get(later.slot) is later:
                del later.parent.children[later.slot]
        body = Body(root.freeze())
    if len(body) < limits.min_parts:
        raise ValueError(
            f"cannot grow a body of {limits.min_parts} parts from "
            f"{[t.value for t in config.random_part_types()]} within the limits"
        )
    renumbered, _ = relabel(body.root, IdAllocator(()), keep_free=False)
    return Body(renumbered)
