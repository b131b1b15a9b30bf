"""HyperNEAT learner: Table 10.2 settings, §8.2.2 selection, learning, determinism, resume."""

from __future__ import annotations

import json
import random
from typing import Any

import numpy as np
import pytest

from firmware.brains.cppn import CPPN
from firmware.learning.hyperneat import HyperNEAT
from firmware.learning.hyperneat_settings import HyperNEATSettings

POINTS = np.random.default_rng(0).uniform(-2.0, 2.0, (40, 6))
TARGET = 0.5 * np.sin(POINTS[:, 0])


def objective(genome: dict[str, Any]) -> float:
    """Synthetic fitness: how well output 0 fits 0.5 sin(x1) (0 is perfect)."""
    out = CPPN.from_json(genome).evaluate(POINTS)
    return -float(np.mean((out[:, 0] - TARGET) ** 2))


def run(learner: HyperNEAT, evaluations: int) -> list[dict[str, Any]]:
    asked = []
    for _ in range(evaluations):
        genome = learner.ask()
        asked.append(genome)
        learner.tell(objective(genome))
    return asked


def test_table_10_2_defaults() -> None:
    s = HyperNEATSettings()
    assert (s.population_size, s.offspring_count, s.elite_count) == (10, 9, 1)
    assert (s.p_weight, s.sigma_weight, s.p_param, s.sigma_param, s.p_augment) == (0.8,) * 5
    config = s.neat_config()
    assert config.weight_mutate_rate == 0.8 and config.weight_mutate_power == 0.8
    assert config.bias_mutate_rate == 0.8 and config.bias_mutate_power == 0.8
    assert config.node_add_prob + config.conn_add_prob == pytest.approx(0.8)
    assert config.single_structural_mutation
    assert HyperNEATSettings.from_json(json.loads(json.dumps(s.to_json()))) == s
    with pytest.raises(ValueError, match="unknown settings"):
        HyperNEATSettings.from_json({"population": 3})


def test_initial_population_is_minimal_and_shares_innovations() -> None:
    learner = HyperNEAT(1)
    cppns = [m.cppn for m in learner.population]
    assert len(cppns) == 10
    for c in cppns:
        assert len(c.nodes) == 3 and len(c.connections) == 18
        assert {(k.source, k.target) for k in c.connections} == {
            (s, t) for s in range(-6, 0) for t in range(3)
        }
    numbering = {(k.source, k.target): k.innovation for k in cppns[0].connections}
    for c in cppns[1:]:
        assert {(k.source, k.target): k.innovation for k in c.connections} == numbering
    assert len({json.dumps(c.to_json()) for c in cppns}) == 10


def test_ask_repeats_until_told_and_none_discards() -> None:
    learner = HyperNEAT(2)
    first = learner.ask()
    assert learner.ask() == first
    learner.tell(None)
    assert learner.ask() == first and learner.evaluations == 0
    learner.tell(1.0)
    assert learner.ask() != first
    with pytest.raises(ValueError, match="not finite"):
        learner.tell(float("nan"))


def test_best_is_the_highest_fitness_told() -> None:
    learner = HyperNEAT(2)
    assert learner.best() is None
    first = learner.ask()
    learner.tell(0.0)
    learner.tell(-1.0)
    assert learner.best() == (first, 0.0)


def test_generation_keeps_the_elite_and_breeds_nine() -> None:
    learner = HyperNEAT(3)
    run(learner, 10)
    assert learner.generation == 1
    best = learner.best()
    assert best is not None
    elite, *offspring = learner.population
    assert elite.cppn.to_json() == best[0] and elite.fitness == best[1]
    assert len(offspring) == 9 and all(m.fitness is None for m in offspring)
    run(learner, 9)  # the elite is not evaluated again
    assert learner.generation == 2 and learner.evaluations == 19


def test_parent_selection_follows_section_8_2_2() -> None:
    learner = HyperNEAT(4)
    fitness = [5.0, 1.0, 2.0, 3.0, 9.0, 0.0]
    species = [1, 1, 1, 2, 3, 3]
    seen_single = 0
    for _ in range(300):
        a, b = learner._parents(fitness, species)
        if species[a] == 2:  # a single-member species: mate with the best of another species
            seen_single += 1
            assert b in (0, 4)
        else:
            assert species[a] == species[b] and a != b
            group = [i for i in range(6) if species[i] == species[a]]
            worst = min(group, key=lambda i: fitness[i])
            assert a != worst  # a binary-tournament winner never is the species' worst
    assert seen_single > 0


def test_learns_a_synthetic_objective() -> None:
    median_gains, best_gains = [], []
    for seed in range(6):
        learner = HyperNEAT(seed)
        run(learner, 10)
        start = np.median([m.fitness for m in learner.last_generation])
        first_best = learner.best()
        run(learner, 9 * 12)
        end = np.median([m.fitness for m in learner.last_generation])
        last_best = learner.best()
        assert first_best is not None and last_best is not None
        median_gains.append(end - start)
        best_gains.append(last_best[1] - first_best[1])
    assert np.mean(median_gains) > 0.3 and min(median_gains) > 0.0
    assert np.mean(best_gains) > 0.05 and sum(g > 0 for g in best_gains) >= 5


def test_resume_proposes_exactly_what_a_straight_run_would() -> None:
    straight = run(HyperNEAT(7), 60)
    for cut in (5, 10, 23):
        learner = HyperNEAT(7)
        head = run(learner, cut)
        state = json.loads(json.dumps(learner.state()))
        tail = run(HyperNEAT.from_state(state), 60 - cut)
        assert head + tail == straight


def test_independent_of_the_global_random_module() -> None:
    a = HyperNEAT(8)
    reference = run(a, 25)
    random.seed(123)
    b = HyperNEAT(8)
    proposals = []
    for _ in range(25):
        before = random.getstate()
        genome = b.ask()
        proposals.append(genome)
        b.tell(objective(genome))
        assert random.getstate() == before
        random.random()
    assert proposals == reference


def test_innovation_numbers_identify_one_gene_each() -> None:
    learner = HyperNEAT(9)
    seen = [CPPN.from_json(g) for g in run(learner, 100)]
    links: dict[int, tuple[int, int]] = {}
    for cppn in seen:
        for c in cppn.connections:
            assert links.setdefault(c.innovation, (c.source, c.target)) == (c.source, c.target)
    assert max(links) < learner.next_innovation
    assert any(len(c.nodes) > 3 for c in seen)
    assert max(n.key for c in seen for n in c.nodes) < learner.next_node


def test_state_errors_name_the_field() -> None:
    state = HyperNEAT(10).state()
    state["population"][3]["cppn"]["nodes"][0]["bias"] = "x"
    with pytest.raises(ValueError, match=r"hyperneat\.population\[3\]\.cppn\.nodes\[0\]\.bias"):
        HyperNEAT.from_state(state)
    with pytest.raises(ValueError, match="not a version-1 hyperneat"):
        HyperNEAT.from_state({"kind": "rlpower"})
