"""(mu + 1)-ES: filling, tournament, replacement, self-adaptation, learning, checkpoint/resume."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from firmware.brains.spline import SplinePolicy
from firmware.learning.base import Learner
from firmware.learning.es import ESConfig, MuPlusOneES, SplineEncoding


@dataclass(frozen=True)
class BoxEncoding:
    """A CPG-like parameter vector in [-2, 2]^n (stands in for any non-spline encoding)."""

    length: int

    @property
    def lower(self) -> NDArray[np.float64]:
        return np.full(self.length, -2.0)

    @property
    def upper(self) -> NDArray[np.float64]:
        return np.full(self.length, 2.0)

    def decode(self, vector: NDArray[np.float64]) -> dict[str, Any]:
        return {"kind": "box", "values": vector.tolist()}

    def to_json(self) -> dict[str, Any]:
        return {"kind": "box", "length": self.length}


TARGET = np.array([1.5, -0.5, 0.25, -1.75, 0.0, 1.0])


def box_fitness(genome: dict[str, Any]) -> float:
    return -float(np.linalg.norm(np.array(genome["values"]) - TARGET))


def spline_fitness(genome: dict[str, Any]) -> float:
    points = np.array(genome["points"])
    target = np.linspace(0.2, 0.8, points.size).reshape(points.shape)
    return -float(np.linalg.norm(points - target))


def test_population_fills_with_seeds_then_uniform_vectors() -> None:
    seed_policy = SplinePolicy(np.full((2, 3), 0.25))
    es = MuPlusOneES.for_splines(2, 3, 1, ESConfig(population_size=4), seeds=[seed_policy])
    assert es.ask() == seed_policy.to_json()
    for i in range(4):
        assert len(es.population) == i
        es.tell(float(i))
    assert len(es.population) == 4
    np.testing.assert_allclose(es.population[0].vector, 0.25)
    assert all(p.sigma == 0.1 for p in es.population)
    # The random ones are inside the bounds and differ from each other.
    vectors = [p.vector for p in es.population[1:]]
    assert all(np.all((v >= 0) & (v <= 1)) for v in vectors)
    assert len({tuple(v) for v in vectors}) == 3


def test_child_replaces_the_worst_only_when_better() -> None:
    es = MuPlusOneES(BoxEncoding(3), 2, ESConfig(population_size=3))
    for fitness in (5.0, 1.0, 3.0):
        es.tell(fitness)
    snapshot = [p.vector.copy() for p in es.population]
    es.tell(1.0)  # equal to the worst: not better, nothing changes
    assert all(np.array_equal(a, p.vector) for a, p in zip(snapshot, es.population, strict=True))
    child = es.ask_vector()
    es.tell(2.0)  # better than the worst (1.0), which sits in slot 1
    assert [p.fitness for p in es.population] == [5.0, 2.0, 3.0]
    np.testing.assert_array_equal(es.population[1].vector, child)
    best = es.best()
    assert best is not None and best[1] == 5.0
    np.testing.assert_array_equal(best[0]["values"], snapshot[0])


def test_children_come_from_tournament_parents_with_mutated_sigma() -> None:
    config = ESConfig(population_size=5, initial_sigma=0.05, tau=0.2)
    es = MuPlusOneES(BoxEncoding(4), 3, config)
    for i in range(5):
        es.tell(float(i))
    # Replay the generator: the pending child was drawn by tournament + sigma + step.
    state = es.state()
    assert state["pending"]["sigma"] != 0.05
    rng = np.random.default_rng(3)
    for _ in range(5):
        rng.uniform(-2.0, 2.0, size=4)
    a, b = rng.choice(5, size=2, replace=False)
    parent = es.population[max(a, b)]  # fitness equals the slot index: the later one wins
    sigma = 0.05 * np.exp(0.2 * rng.standard_normal())
    step = rng.standard_normal(4) * sigma * 4.0
    assert state["pending"]["sigma"] == pytest.approx(sigma)
    np.testing.assert_allclose(es.ask_vector(), np.clip(parent.vector + step, -2.0, 2.0))


def test_sigma_stays_within_its_bounds() -> None:
    config = ESConfig(
        population_size=3, initial_sigma=0.01, tau=3.0, min_sigma=0.005, max_sigma=0.02
    )
    es = MuPlusOneES(BoxEncoding(2), 4, config)
    sigmas = []
    for i in range(60):
        es.tell(float(i % 5))
        sigmas.append(es.state()["pending"]["sigma"])
    assert min(sigmas) >= 0.005 and max(sigmas) <= 0.02
    assert {0.005, 0.02} <= set(sigmas)  # tau = 3 hits both clamps


@pytest.mark.parametrize("kind", ["box", "spline"])
def test_es_improves_a_synthetic_objective(kind: str) -> None:
    starts, ends = [], []
    for seed in range(4):
        if kind == "box":
            es = MuPlusOneES(BoxEncoding(6), seed)
            fitness = box_fitness
        else:
            es = MuPlusOneES.for_splines(2, 4, seed)
            fitness = spline_fitness
        for _ in range(es.config.population_size):
            es.tell(fitness(es.ask()))
        first = es.best()
        assert first is not None
        starts.append(first[1])
        for _ in range(300):
            genome = es.ask()
            if kind == "box":
                assert all(-2.0 <= v <= 2.0 for v in genome["values"])
            es.tell(fitness(genome))
        best = es.best()
        assert best is not None
        ends.append(best[1])
    # Fitness is minus the distance to the target: the distance shrinks to a small fraction.
    assert np.mean(ends) > 0.25 * np.mean(starts)
    assert all(e >= s for s, e in zip(starts, ends, strict=True))  # elitist


def run(
    evaluations: int, es: MuPlusOneES | None = None, encoding: Any = None
) -> tuple[MuPlusOneES, list[dict[str, Any]]]:
    es = es or MuPlusOneES(encoding, 6, ESConfig(population_size=4), seeds=[np.zeros(6)])
    fitness = box_fitness if isinstance(es.encoding, BoxEncoding) else spline_fitness
    proposals = []
    for i in range(evaluations):
        proposals.append(es.ask())
        if i % 6 == 2:
            es.tell(None)
            assert es.ask() == proposals[-1]
        es.tell(fitness(es.ask()))
    return es, proposals


@pytest.mark.parametrize("encoding", [BoxEncoding(6), SplineEncoding(2, 3)])
def test_checkpoint_resume_gives_the_same_proposals(encoding: Any) -> None:
    _, straight = run(20, encoding=encoding)
    first, proposals = run(10, encoding=encoding)
    data = json.loads(json.dumps(first.state()))
    if isinstance(encoding, BoxEncoding):
        with pytest.raises(ValueError, match="needs its encoding passed in"):
            MuPlusOneES.from_state(data)
        with pytest.raises(ValueError, match="does not match"):
            MuPlusOneES.from_state(data, BoxEncoding(5))
        restored = MuPlusOneES.from_state(data, encoding)
    else:
        restored = MuPlusOneES.from_state(data)  # spline encodings rebuild themselves
    assert restored.state() == first.state()
    _, rest = run(10, restored)
    assert proposals + rest == straight


def test_resume_before_the_population_is_full_keeps_the_seeds() -> None:
    seeds = [np.full(6, 0.5), np.full(6, -0.5), np.full(6, 1.0)]
    es = MuPlusOneES(BoxEncoding(6), 9, ESConfig(population_size=5), seeds=seeds)
    es.tell(1.0)
    restored = MuPlusOneES.from_state(json.loads(json.dumps(es.state())), BoxEncoding(6))
    for expected in seeds[1:]:
        np.testing.assert_array_equal(restored.ask_vector(), expected)
        restored.tell(0.0)


def test_bad_input_is_a_clear_error() -> None:
    es = MuPlusOneES(BoxEncoding(2), 0)
    with pytest.raises(ValueError, match="es fitness"):
        es.tell(float("nan"))
    with pytest.raises(ValueError, match=r"es seeds\[0\]: 3 genes"):
        MuPlusOneES(BoxEncoding(2), 0, seeds=[np.zeros(3)])
    with pytest.raises(ValueError, match="initial_sigma"):
        ESConfig(initial_sigma=5.0)
    state = es.state()
    state["population"] = [{"vector": [0.0, "x"], "sigma": 0.1, "fitness": 1.0}]
    with pytest.raises(ValueError, match=r"es state\.population\[0\]\.vector\[1\]"):
        MuPlusOneES.from_state(state, BoxEncoding(2))
    with pytest.raises(ValueError, match="policy is"):
        SplineEncoding(2, 3).encode(SplinePolicy(np.full((2, 4), 0.5)))


def test_learner_protocol_and_spline_genomes() -> None:
    learner: Learner = MuPlusOneES.for_splines(3, 5, 0, period_s=0.7)
    genome = learner.ask()
    assert genome["kind"] == "spline" and genome["period_s"] == 0.7
    policy = SplinePolicy.from_json(genome)
    assert policy.points.shape == (3, 5)
    assert learner.best() is None
    learner.tell(-3.0)  # any finite fitness works, negative included
    best = learner.best()
    assert best is not None and best == (genome, -3.0)
