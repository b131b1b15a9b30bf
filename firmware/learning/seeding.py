"""Seeding a newborn's HyperNEAT population from its parents; parental retention (README.md)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np

from firmware.brains.cppn import CPPN, CPPNConnection, CPPNNode, GeneSet
from firmware.brains.json_fields import as_list, field, require_kind, require_object
from firmware.learning.hyperneat import HyperNEAT, Inheritance
from firmware.learning.hyperneat_settings import HyperNEATSettings

Scheme = Literal["5+5", "3+3+4"]
# scheme -> (from parent A, from parent B, new random CPPNs)
SCHEMES: dict[str, tuple[int, int, int]] = {"5+5": (5, 5, 0), "3+3+4": (3, 3, 4)}
HERITAGE_KIND = "cppn-heritage"


def offset_cppn(cppn: CPPN, innovation_offset: int, node_offset: int) -> CPPN:
    """The CPPN with innovation numbers and hidden-node keys shifted (inputs/outputs kept)."""

    def key(k: int) -> int:
        return k + node_offset if k >= cppn.n_outputs else k

    nodes = tuple(CPPNNode(key(n.key), n.activation, n.bias) for n in cppn.nodes)
    connections = tuple(
        CPPNConnection(
            c.innovation + innovation_offset, key(c.source), key(c.target), c.weight, c.enabled
        )
        for c in cppn.connections
    )
    return CPPN(nodes, connections, cppn.n_inputs, cppn.n_outputs)


def merge_parents(parent_a: Sequence[CPPN], parent_b: Sequence[CPPN]) -> list[CPPN]:
    """A's CPPNs unchanged, then B's with numbers offset above all of A's (module docstring)."""
    innovation_offset = max((c.innovation for p in parent_a for c in p.connections), default=0)
    top_hidden = max(
        (n.key for p in parent_a for n in p.nodes if n.key >= p.n_outputs), default=None
    )
    outputs = min((p.n_outputs for p in parent_b), default=0)
    node_offset = 0 if top_hidden is None else top_hidden + 1 - outputs
    return [*parent_a, *(offset_cppn(p, innovation_offset, node_offset) for p in parent_b)]


def seed_learner(
    parent_a: Sequence[CPPN],
    parent_b: Sequence[CPPN],
    rng: np.random.Generator | int,
    scheme: Scheme = "5+5",
    settings: HyperNEATSettings | None = None,
) -> HyperNEAT:
    """A newborn's HyperNEAT learner seeded from its parents' CPPNs (each list best first)."""
    if scheme not in SCHEMES:
        raise ValueError(f"seeding scheme: {scheme!r} is not one of {', '.join(SCHEMES)}")
    take_a, take_b, fresh = SCHEMES[scheme]
    for name, parent, take in (("parent_a", parent_a, take_a), ("parent_b", parent_b, take_b)):
        if len(parent) < take:
            raise ValueError(f"seeding {scheme}: {name} offers {len(parent)} CPPNs, needs {take}")
    chosen = merge_parents(parent_a[:take_a], parent_b[:take_b])
    settings = settings or HyperNEATSettings()
    if len(chosen) + fresh != settings.population_size:
        raise ValueError(
            f"seeding {scheme}: makes {len(chosen) + fresh} CPPNs, "
            f"population size is {settings.population_size}"
        )
    return HyperNEAT(rng, settings, initial=chosen, parental=GeneSet.of(chosen))


def seed_from_parents(
    parent_a: HyperNEAT,
    parent_b: HyperNEAT,
    rng: np.random.Generator | int,
    inheritance: Inheritance = "lamarckian",
    scheme: Scheme = "5+5",
    settings: HyperNEATSettings | None = None,
) -> HyperNEAT:
    """`seed_learner` from the parents' own learners (Lamarckian or Darwinian heritage)."""
    return seed_learner(
        parent_a.heritage(inheritance), parent_b.heritage(inheritance), rng, scheme, settings
    )


def parental_retention(cppn: CPPN, parental: GeneSet) -> float:
    """Share of the CPPN's hidden nodes + connections that came from the parents."""
    genes = cppn.genes()
    total = len(genes.nodes) + len(genes.innovations)
    if total == 0:
        return 1.0
    inherited = len(genes.nodes & parental.nodes) + len(genes.innovations & parental.innovations)
    return inherited / total


def heritage_to_json(cppns: Sequence[CPPN]) -> dict[str, Any]:
    """A parent's CPPNs (best first) as one JSON object, for sending to the mating server."""
    return {"kind": HERITAGE_KIND, "cppns": [c.to_json() for c in cppns]}


def heritage_from_json(data: Any, where: str = "heritage") -> list[CPPN]:
    """Parse `heritage_to_json` output; ValueError naming the bad field."""
    obj = require_object(data, where)
    require_kind(obj, HERITAGE_KIND, where)
    items = as_list(field(obj, "cppns", where), f"{where}.cppns")
    return [CPPN.from_json(c, f"{where}.cppns[{i}]") for i, c in enumerate(items)]
