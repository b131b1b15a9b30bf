"""HyperNEAT lifetime learner: NEAT evolves CPPNs that write the body's CPG (see README.md)."""

from __future__ import annotations

import math
import random
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import count
from typing import Any, Literal

import neat
import numpy as np

from firmware.brains.cppn import (
    CPPN,
    CPPNConnection,
    CPPNNode,
    GeneSet,
)
from firmware.brains.json_fields import as_float, as_int, as_list, field, require_object
from firmware.learning.hyperneat_settings import HyperNEATSettings
from firmware.learning.random_state import generator_from_state, generator_state, make_generator

KIND = "hyperneat"
STATE_VERSION = 1
Inheritance = Literal["lamarckian", "darwinian"]


@dataclass(frozen=True)
class Member:
    """A CPPN of the population and its fitness (None until evaluated)."""

    cppn: CPPN
    fitness: float | None = None

    def to_json(self) -> dict[str, Any]:
        """{"cppn": ..., "fitness": ...}."""
        return {"cppn": self.cppn.to_json(), "fitness": self.fitness}

    @classmethod
    def from_json(cls, data: Any, where: str) -> Member:
        """Parse `to_json` output."""
        obj = require_object(data, where)
        fitness = obj.get("fitness")
        return cls(
            CPPN.from_json(field(obj, "cppn", where), f"{where}.cppn"),
            None if fitness is None else as_float(fitness, f"{where}.fitness"),
        )


def _rank(member: Member) -> float:
    """Sort key: fitness, unevaluated members last."""
    return -math.inf if member.fitness is None else member.fitness


@contextmanager
def _seeded_random(rng: np.random.Generator) -> Iterator[None]:
    """Run neat-python's global-`random` draws from a seed taken from `rng`; restore afterwards."""
    saved = random.getstate()
    random.seed(int(rng.integers(0, 2**63)))
    try:
        yield
    finally:
        random.setstate(saved)


def to_neat(cppn: CPPN, key: int = 0, fitness: float | None = None) -> Any:
    """The CPPN as a neat-python DefaultGenome."""
    genome = neat.DefaultGenome(key)
    for node in cppn.nodes:
        gene = neat.DefaultNodeGene(node.key)
        gene.bias = node.bias
        gene.response = 1.0
        gene.activation = node.activation
        gene.aggregation = "sum"
        gene.time_constant = 1.0
        genome.nodes[node.key] = gene
    for c in cppn.connections:
        conn = neat.DefaultConnectionGene((c.source, c.target), innovation=c.innovation)
        conn.weight = c.weight
        conn.enabled = c.enabled
        genome.connections[(c.source, c.target)] = conn
    genome.fitness = fitness
    return genome


def from_neat(genome: Any, n_inputs: int, n_outputs: int) -> CPPN:
    """A neat-python DefaultGenome as a CPPN (nodes by key, connections by innovation)."""
    nodes = tuple(
        CPPNNode(int(k), str(g.activation), float(g.bias)) for k, g in sorted(genome.nodes.items())
    )
    genes = sorted(genome.connections.values(), key=lambda g: g.innovation)
    connections = tuple(
        CPPNConnection(int(g.innovation), int(g.key[0]), int(g.key[1]), float(g.weight), g.enabled)
        for g in genes
    )
    return CPPN(nodes, connections, n_inputs, n_outputs)


class HyperNEAT:
    """The HyperNEAT learner (Learner protocol): ask() -> {"kind": "cppn"}, tell(fitness)."""

    def __init__(
        self,
        rng: np.random.Generator | int,
        settings: HyperNEATSettings | None = None,
        initial: Sequence[CPPN] = (),
        parental: GeneSet | None = None,
    ) -> None:
        """A new learner; `initial` CPPNs (e.g. inherited) come first, random minimal ones fill up.

        `parental` names the inherited genes, for parental retention (firmware.learning.seeding).
        """
        self._settings = settings or HyperNEATSettings()
        self._rng = make_generator(rng)
        self._config = self._settings.neat_config()
        s = self._settings
        if len(initial) > s.population_size:
            raise ValueError(
                f"hyperneat: {len(initial)} initial CPPNs > population {s.population_size}"
            )
        for i, c in enumerate(initial):
            if (c.n_inputs, c.n_outputs) != (s.n_inputs, s.n_outputs):
                raise ValueError(
                    f"hyperneat initial[{i}]: {c.n_inputs}/{c.n_outputs} inputs/outputs, "
                    f"settings say {s.n_inputs}/{s.n_outputs}"
                )
        self._next_innovation = 1 + max(
            (g.innovation for c in initial for g in c.connections), default=0
        )
        self._next_node = 1 + max(
            (n.key for c in initial for n in c.nodes), default=s.n_outputs - 1
        )
        fresh = self.random_cppns(s.population_size - len(initial))
        self._population = [Member(c) for c in (*initial, *fresh)]
        self._species: list[tuple[int, CPPN]] = []
        self._next_species = 1
        self._generation = 0
        self._evaluations = 0
        self._best: Member | None = None
        self._birth: list[Member] = []
        self._previous: list[Member] = []
        self._parental = parental

    # --- Learner protocol -------------------------------------------------------------

    def ask(self) -> dict[str, Any]:
        """The next CPPN to evaluate (the same one until it is told a fitness)."""
        return self._population[self._cursor()].cppn.to_json()

    def tell(self, fitness: float | None) -> None:
        """Fitness of the CPPN last asked for; None discards the evaluation (it is asked again)."""
        if fitness is None:
            return
        value = as_float(fitness, "hyperneat fitness")
        index = self._cursor()
        member = Member(self._population[index].cppn, value)
        self._population[index] = member
        self._evaluations += 1
        if self._best is None or value > _rank(self._best):
            self._best = member
        if all(m.fitness is not None for m in self._population):
            self._next_generation()

    def best(self) -> tuple[dict[str, Any], float] | None:
        """The best CPPN evaluated so far and its fitness."""
        if self._best is None or self._best.fitness is None:
            return None
        return self._best.cppn.to_json(), self._best.fitness

    # --- inspection ------------------------------------------------------------------

    @property
    def settings(self) -> HyperNEATSettings:
        """The parameters."""
        return self._settings

    @property
    def generation(self) -> int:
        """Generations completed."""
        return self._generation

    @property
    def evaluations(self) -> int:
        """Fitness values received."""
        return self._evaluations

    @property
    def population(self) -> tuple[Member, ...]:
        """The current generation (elites first, with their fitness)."""
        return tuple(self._population)

    @property
    def last_generation(self) -> tuple[Member, ...]:
        """The last fully evaluated generation (empty before the first is complete)."""
        return tuple(self._previous)

    @property
    def species(self) -> tuple[tuple[int, CPPN], ...]:
        """(species id, representative) from the last speciation."""
        return tuple(self._species)

    @property
    def parental(self) -> GeneSet | None:
        """The genes inherited from the parents (None for a learner started from scratch)."""
        return self._parental

    @property
    def next_innovation(self) -> int:
        """The innovation number the next new connection gene would get."""
        return self._next_innovation

    @property
    def next_node(self) -> int:
        """The key the next new hidden node would get."""
        return self._next_node

    def heritage(self, inheritance: Inheritance) -> list[CPPN]:
        """The CPPNs this robot passes on, best first.

        lamarckian: what it learned: the last bred-from generation plus the evaluated members
        of the current one, by fitness. darwinian: what it was born with (its first
        generation), ranked by the fitness those CPPNs had on this body (unevaluated last).
        """
        if inheritance == "darwinian":
            pool = self._birth or self._population
        elif inheritance == "lamarckian":
            pool = self._previous + [m for m in self._population if m.fitness is not None]
            if not pool:
                pool = self._population
        else:
            raise ValueError(f"hyperneat heritage: unknown inheritance {inheritance!r}")
        ranked: list[Member] = []
        for m in sorted(pool, key=_rank, reverse=True):
            if all(m.cppn != r.cppn for r in ranked):
                ranked.append(m)
        return [m.cppn for m in ranked]

    def random_cppns(self, number: int) -> list[CPPN]:
        """New minimal CPPNs (all inputs to all outputs), with fresh innovation numbers."""
        if number <= 0:
            return []
        config = self._config
        config.innovation_tracker = neat.InnovationTracker(self._next_innovation - 1)
        made = []
        with _seeded_random(self._rng):
            for k in range(number):
                genome = neat.DefaultGenome(k)
                genome.configure_new(config)
                made.append(from_neat(genome, self._settings.n_inputs, self._settings.n_outputs))
        self._next_innovation = config.innovation_tracker.global_counter + 1
        return made

    # --- breeding ----------------------------------------------------------------------

    def _cursor(self) -> int:
        for i, m in enumerate(self._population):
            if m.fitness is None:
                return i
        raise AssertionError("every member evaluated, but the next generation was not bred")

    def _speciate(self, members: Sequence[Member], genomes: Sequence[Any]) -> list[int]:
        """Species id of each member; updates the representatives (best member of each)."""
        config = self._config
        threshold = self._settings.compatibility_threshold
        reps = [(sid, to_neat(rep)) for sid, rep in self._species]
        assigned: list[int] = []
        for genome in genomes:
            scored = [(rep.distance(genome, config), sid) for sid, rep in reps]
            close = [(d, sid) for d, sid in scored if d < threshold]
            if close:
                assigned.append(min(close)[1])
            else:
                sid = self._next_species
                self._next_species += 1
                reps.append((sid, genome))
                assigned.append(sid)
        new_species: list[tuple[int, CPPN]] = []
        for sid, _ in reps:
            group = [i for i, s in enumerate(assigned) if s == sid]
            if group:
                best = max(group, key=lambda i: (_rank(members[i]), -i))
                new_species.append((sid, members[best].cppn))
        self._species = new_species
        return assigned

    def _tournament(self, candidates: Sequence[int], fitness: Sequence[float]) -> int:
        """Binary tournament: the fitter of two distinct random candidates (first on ties)."""
        if len(candidates) == 1:
            return candidates[0]
        a, b = self._rng.choice(len(candidates), size=2, replace=False)
        first, second = candidates[int(a)], candidates[int(b)]
        return second if fitness[second] > fitness[first] else first

    def _parents(self, fitness: Sequence[float], species: Sequence[int]) -> tuple[int, int]:
        everyone = list(range(len(fitness)))
        chosen = species[self._tournament(everyone, fitness)]
        group = [i for i in everyone if species[i] == chosen]
        if len(group) >= 2:
            first = self._tournament(group, fitness)
            second = self._tournament([i for i in group if i != first], fitness)
            return first, second
        others = sorted({s for s in species if s != chosen})
        if not others:
            return group[0], group[0]
        other = others[int(self._rng.integers(len(others)))]
        best = max((i for i in everyone if species[i] == other), key=lambda i: (fitness[i], -i))
        return group[0], best

    def _next_generation(self) -> None:
        members = list(self._population)
        fitness = [_rank(m) for m in members]
        s = self._settings
        genomes = [to_neat(m.cppn, i, fitness[i]) for i, m in enumerate(members)]
        species = self._speciate(members, genomes)
        order = sorted(range(len(members)), key=lambda i: (-fitness[i], i))
        new = [members[i] for i in order[: s.elite_count]]
        config = self._config
        config.innovation_tracker = neat.InnovationTracker(self._next_innovation - 1)
        config.node_indexer = count(self._next_node)
        with _seeded_random(self._rng):
            for k in range(s.offspring_count):
                a, b = self._parents(fitness, species)
                child = neat.DefaultGenome(len(members) + k)
                child.configure_crossover(genomes[a], genomes[b], config)
                child.mutate(config)
                new.append(Member(from_neat(child, s.n_inputs, s.n_outputs)))
        self._next_innovation = config.innovation_tracker.global_counter + 1
        self._next_node = next(config.node_indexer)
        if self._generation == 0:
            self._birth = members
        self._previous = members
        self._population = new
        self._generation += 1

    # --- checkpoint ----------------------------------------------------------------------

    def state(self) -> dict[str, Any]:
        """Everything needed to resume, as JSON."""
        return {
            "kind": KIND,
            "version": STATE_VERSION,
            "settings": self._settings.to_json(),
            "rng": generator_state(self._rng),
            "generation": self._generation,
            "evaluations": self._evaluations,
            "next_innovation": self._next_innovation,
            "next_node": self._next_node,
            "next_species": self._next_species,
            "population": [m.to_json() for m in self._population],
            "species": [{"id": sid, "representative": c.to_json()} for sid, c in self._species],
            "best": None if self._best is None else self._best.to_json(),
            "birth": [m.to_json() for m in self._birth],
            "previous": [m.to_json() for m in self._previous],
            "parental": None if self._parental is None else self._parental.to_json(),
        }

    @classmethod
    def from_state(cls, state: Any, where: str = "hyperneat") -> HyperNEAT:
        """Resume from `state()` output; ValueError naming the bad field."""
        obj = require_object(state, where)
        if obj.get("kind") != KIND or obj.get("version") != STATE_VERSION:
            raise ValueError(f"{where}: not a version-{STATE_VERSION} {KIND} learner state")
        settings = HyperNEATSettings.from_json(field(obj, "settings", where), f"{where}.settings")

        def members(name: str) -> list[Member]:
            items = as_list(field(obj, name, where), f"{where}.{name}")
            return [Member.from_json(m, f"{where}.{name}[{i}]") for i, m in enumerate(items)]

        population = members("population")
        if len(population) != settings.population_size:
            raise ValueError(
                f"{where}.population: {len(population)} members, settings say "
                f"{settings.population_size}"
            )
        if all(m.fitness is not None for m in population):
            raise ValueError(f"{where}.population: nothing left to evaluate")
        learner = cls.__new__(cls)
        learner._settings = settings
        learner._rng = generator_from_state(field(obj, "rng", where), f"{where}.rng")
        learner._config = settings.neat_config()
        learner._generation = as_int(field(obj, "generation", where), f"{where}.generation", 0)
        learner._evaluations = as_int(field(obj, "evaluations", where), f"{where}.evaluations", 0)
        learner._next_innovation = as_int(
            field(obj, "next_innovation", where), f"{where}.next_innovation", 1
        )
        learner._next_node = as_int(field(obj, "next_node", where), f"{where}.next_node", 0)
        learner._next_species = as_int(
            field(obj, "next_species", where), f"{where}.next_species", 1
        )
        learner._population = population
        everything = [m.cppn for m in population]
        top_innovation = max((c.innovation for p in everything for c in p.connections), default=0)
        top_node = max((n.key for p in everything for n in p.nodes), default=0)
        if learner._next_innovation <= top_innovation or learner._next_node <= top_node:
            raise ValueError(f"{where}: next_innovation/next_node not above the population's")
        species = []
        for i, item in enumerate(as_list(field(obj, "species", where), f"{where}.species")):
            w = f"{where}.species[{i}]"
            sp = require_object(item, w)
            species.append(
                (
                    as_int(field(sp, "id", w), f"{w}.id", 1),
                    CPPN.from_json(field(sp, "representative", w), f"{w}.representative"),
                )
            )
        learner._species = species
        best = obj.get("best")
        learner._best = None if best is None else Member.from_json(best, f"{where}.best")
        learner._birth = members("birth")
        learner._previous = members("previous")
        parental = obj.get("parental")
        learner._parental = (
            None if parental is None else GeneSet.from_json(parental, f"{where}.parental")
        )
        return learner
