"""Edits of a RoboGen brain section that follow edits of the body: neurons belong to parts.

RoboGen numbers a part's neurons (its "io ids") sensors and motors first, then the hidden
neurons declared on it, in declaration order; weights and params name a neuron by part id and
io id, so removing a hidden neuron moves the later ones of its part down by one.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

from genome.body import Body
from genome.genome import RoboGenBrain
from genome.parts import spec


def hidden_per_part(brain: RoboGenBrain | None) -> dict[str, int]:
    """How many hidden neurons each part carries."""
    counts: dict[str, int] = {}
    if brain is not None:
        for part_id, _ in brain.hidden:
            counts[part_id] = counts.get(part_id, 0) + 1
    return counts


def drop_parts(brain: RoboGenBrain, removed: Collection[str]) -> RoboGenBrain:
    """The brain without neurons, weights and params of removed parts."""
    if not removed:
        return brain
    return RoboGenBrain(
        hidden=tuple(h for h in brain.hidden if h[0] not in removed),
        weights=tuple(w for w in brain.weights if w[0] not in removed and w[2] not in removed),
        params=tuple(p for p in brain.params if p[0] not in removed),
    )


def carried(brain: RoboGenBrain, mapping: Mapping[str, str]) -> RoboGenBrain:
    """The entries of brain that lie wholly within the mapped parts, under their new ids.

    Weights between a moved subtree and the rest of its old body are not carried.
    """
    return RoboGenBrain(
        hidden=tuple((mapping[h[0]], h[1]) for h in brain.hidden if h[0] in mapping),
        weights=tuple(
            (mapping[w[0]], w[1], mapping[w[2]], w[3], w[4])
            for w in brain.weights
            if w[0] in mapping and w[2] in mapping
        ),
        params=tuple((mapping[p[0]], p[1], p[2], p[3]) for p in brain.params if p[0] in mapping),
    )


def merged(a: RoboGenBrain | None, b: RoboGenBrain | None) -> RoboGenBrain | None:
    """Both brains' entries, a's first; None when both are None."""
    if a is None:
        return b
    if b is None:
        return a
    return RoboGenBrain(a.hidden + b.hidden, a.weights + b.weights, a.params + b.params)


def remove_hidden_neuron(brain: RoboGenBrain, index: int, body: Body) -> RoboGenBrain:
    """The brain without hidden neuron `index`, its weights and params; later hidden neurons
    of the same part move down one io id."""
    part_id = brain.hidden[index][0]
    try:
        part_type = body.part(part_id).type
        base = spec(part_type).inputs + spec(part_type).outputs
    except KeyError:
        base = 0
    gone = base + sum(1 for h in brain.hidden[:index] if h[0] == part_id)

    def shifted(io: int) -> int:
        return io - 1 if io > gone else io

    weights = []
    for src, src_io, dst, dst_io, w in brain.weights:
        if (src == part_id and src_io == gone) or (dst == part_id and dst_io == gone):
            continue
        if src == part_id:
            src_io = shifted(src_io)
        if dst == part_id:
            dst_io = shifted(dst_io)
        weights.append((src, src_io, dst, dst_io, w))
    params = []
    for p_part, io, kind, values in brain.params:
        if p_part == part_id:
            if io == gone:
                continue
            io = shifted(io)
        params.append((p_part, io, kind, values))
    hidden = brain.hidden[:index] + brain.hidden[index + 1 :]
    return RoboGenBrain(hidden, tuple(weights), tuple(params))


def remove_connection(brain: RoboGenBrain, index: int) -> RoboGenBrain:
    """The brain without weight `index`."""
    weights = brain.weights[:index] + brain.weights[index + 1 :]
    return RoboGenBrain(brain.hidden, weights, brain.params)


def describe_weight(weight: tuple[str, int, str, int, float]) -> str:
    """A weight as 'src io -> dst io'."""
    return f"{weight[0]} {weight[1]} -> {weight[2]} {weight[3]}"
