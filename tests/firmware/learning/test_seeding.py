"""Lamarckian / Darwinian seeding, innovation offsets and parental retention."""

from __future__ import annotations

import json
import random
from itertools import count

import neat
import pytest

from firmware.brains.cppn import CPPN, GeneSet
from firmware.learning.hyperneat import HyperNEAT, from_neat, to_neat
from firmware.learning.seeding import (
    heritage_from_json,
    heritage_to_json,
    merge_parents,
    parental_retention,
    seed_from_parents,
    seed_learner,
)
from tests.firmware.learning.test_hyperneat import objective, run


def _parent(seed: int, evaluations: int = 64) -> HyperNEAT:
    learner = HyperNEAT(seed)
    run(learner, evaluations)
    return learner


def _assert_one_gene_per_number(cppns: list[CPPN]) -> None:
    links: dict[int, tuple[int, int]] = {}
    for cppn in cppns:
        for c in cppn.connections:
            assert links.setdefault(c.innovation, (c.source, c.target)) == (c.source, c.target)


def _add_node(cppn: CPPN, seed: int) -> CPPN:
    """The CPPN after one add-node mutation (neat-python's operator)."""
    config = HyperNEAT(0).settings.neat_config()
    top = max(c.innovation for c in cppn.connections)
    config.innovation_tracker = neat.InnovationTracker(top)
    config.node_indexer = count(max(n.key for n in cppn.nodes) + 1)
    genome = to_neat(cppn)
    state = random.getstate()
    random.seed(seed)
    genome.mutate_add_node(config)
    random.setstate(state)
    return from_neat(genome, cppn.n_inputs, cppn.n_outputs)


def test_merged_parents_keep_innovation_numbers_unique() -> None:
    a, b = _parent(1), _parent(2)
    best_a, best_b = a.heritage("lamarckian")[:5], b.heritage("lamarckian")[:5]
    # Separate runs reuse numbers for different genes...
    raw = GeneSet.of(best_a).innovations & GeneSet.of(best_b).innovations
    assert raw
    merged = merge_parents(best_a, best_b)
    _assert_one_gene_per_number(merged)
    genes_a, genes_b = GeneSet.of(merged[:5]), GeneSet.of(merged[5:])
    assert not genes_a.innovations & genes_b.innovations
    assert not genes_a.nodes & genes_b.nodes
    assert any(len(c.nodes) > 3 for c in merged[5:])
    # ... and the child's own run keeps them unique.
    child = seed_learner(best_a, best_b, rng=3)
    seen = [m.cppn for m in child.population] + [CPPN.from_json(g) for g in run(child, 60)]
    _assert_one_gene_per_number(seen)


def test_five_plus_five() -> None:
    a, b = _parent(4), _parent(5)
    child = seed_from_parents(a, b, rng=6, inheritance="lamarckian", scheme="5+5")
    population = [m.cppn for m in child.population]
    assert all(m.fitness is None for m in child.population)
    assert population[:5] == a.heritage("lamarckian")[:5]
    assert (
        population[5:]
        == merge_parents(a.heritage("lamarckian")[:5], b.heritage("lamarckian")[:5])[5:]
    )
    assert child.parental == GeneSet.of(population)
    assert all(parental_retention(c, child.parental) == 1.0 for c in population)


def test_three_plus_three_plus_four() -> None:
    a, b = _parent(4), _parent(5)
    ranked_a, ranked_b = a.heritage("lamarckian"), b.heritage("lamarckian")
    child = seed_learner(ranked_a, ranked_b, rng=7, scheme="3+3+4")
    population = [m.cppn for m in child.population]
    assert population[:3] == ranked_a[:3]
    assert population[3:6] == merge_parents(ranked_a[:3], ranked_b[:3])[3:]
    parental = child.parental
    assert parental is not None and parental == GeneSet.of(population[:6])
    top = max(parental.innovations)
    for fresh in population[6:]:
        assert len(fresh.nodes) == 3 and len(fresh.connections) == 18
        assert min(c.innovation for c in fresh.connections) > top
        assert parental_retention(fresh, parental) == 0.0


def test_heritage_lamarckian_is_learned_and_darwinian_is_inborn() -> None:
    parent = _parent(8, evaluations=10)
    born = parent.last_generation
    run(parent, 45)
    darwinian = parent.heritage("darwinian")
    by_birth_fitness = sorted(born, key=lambda m: m.fitness or 0.0, reverse=True)
    assert darwinian == [m.cppn for m in by_birth_fitness]
    lamarckian = parent.heritage("lamarckian")
    scores = {json.dumps(c.to_json()): objective(c.to_json()) for c in lamarckian}
    values = [scores[json.dumps(c.to_json())] for c in lamarckian]
    assert values == sorted(values, reverse=True)
    assert lamarckian[0].to_json() == parent.best()[0]  # type: ignore[index]
    with pytest.raises(ValueError, match="unknown inheritance"):
        parent.heritage("epigenetic")  # type: ignore[arg-type]


def test_parental_retention_falls_with_structural_mutations() -> None:
    parent = _parent(9).heritage("lamarckian")[0]
    parental = GeneSet.of([parent])
    assert parental_retention(parent, parental) == 1.0
    once = _add_node(parent, 1)
    total = len(parent.connections) + len(parent.nodes) - 3
    assert parental_retention(once, parental) == pytest.approx(total / (total + 3))
    twice = _add_node(once, 2)
    assert parental_retention(twice, parental) == pytest.approx(total / (total + 6))
    assert parental_retention(_parent(10).heritage("lamarckian")[0], parental) < 1.0


def test_retention_over_a_childs_learning() -> None:
    a, b = _parent(11), _parent(12)
    child = seed_from_parents(a, b, rng=13)
    assert child.parental is not None
    best = child.best()
    assert best is None
    run(child, 100)
    best = child.best()
    assert best is not None
    assert 0.0 < parental_retention(CPPN.from_json(best[0]), child.parental) <= 1.0
    resumed = HyperNEAT.from_state(json.loads(json.dumps(child.state())))
    assert resumed.parental == child.parental


def test_errors_and_heritage_json() -> None:
    a = _parent(14, evaluations=10).heritage("lamarckian")
    with pytest.raises(ValueError, match="not one of"):
        seed_learner(a, a, rng=0, scheme="4+4+2")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="parent_b offers 2 CPPNs, needs 5"):
        seed_learner(a, a[:2], rng=0)
    assert heritage_from_json(json.loads(json.dumps(heritage_to_json(a)))) == a
    with pytest.raises(ValueError, match=r"heritage\.cppns\[0\]"):
        heritage_from_json({"kind": "cppn-heritage", "cppns": [{"kind": "spline"}]})
