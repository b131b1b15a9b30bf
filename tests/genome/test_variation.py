"""Random bodies, subtree crossover and the mutations of thesis Table 3.1."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from genome.body import Body, Part
from genome.genome import Genome, RoboGenBrain
from genome.parts import PartType, spec
from genome.subtrees import IdAllocator
from genome.validation import Limits, is_valid
from genome.variation import (
    VariationConfig,
    VariationResult,
    crossover,
    mutate,
    random_body,
    random_genome,
    reproduce,
)
from tests.genome.bodies import chain, leaf, spider9
from tests.genome.random_trees import bodies

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SEEDS = st.integers(0, 2**32 - 1)
ALL_TYPES = tuple(PartType)
CONFIGS = st.sampled_from(
    [
        VariationConfig(),
        VariationConfig(part_types=ALL_TYPES, p_mutate_orientation=0.1, p_mutate_parameter=0.5),
        VariationConfig(limits=Limits(min_parts=5, max_parts=15)),
        VariationConfig(
            p_remove_subtree=0.5,
            p_duplicate_subtree=0.5,
            p_swap_subtree=0.5,
            p_add_part=0.5,
            part_types=ALL_TYPES,
            limits=Limits(max_parts=50),
        ),
    ]
)
# Only one operator at a time, and no random parts unless asked.
QUIET = VariationConfig(
    p_remove_subtree=0.0,
    p_duplicate_subtree=0.0,
    p_swap_subtree=0.0,
    p_remove_hidden_neuron=0.0,
    p_remove_neural_connection=0.0,
    p_mutate_parameter=0.0,
    p_add_part=0.0,
    new_part_colour="RED",
)


def coloured(seed: int, colour: str, config: VariationConfig, name: str) -> Genome:
    """A random parent whose parts all carry one colour."""
    return random_genome(seed, replace(config, new_part_colour=colour), name=name)


def ids_of(body: Body) -> list[str]:
    return [p.id for p in body.parts()]


def shape(part: Part) -> tuple[object, ...]:
    """A subtree without its ids: types, orientations, colours, params and slots."""
    kids = tuple((s, shape(c)) for s, c in part.children)
    return (part.type, part.orientation, part.colour, part.params, kids)


def check_result(result: VariationResult, limits: Limits, valid_parents: bool = True) -> None:
    if result.child is None:
        assert result.reason and result.reason != "ok"
        # Valid parents may fail to fit, never be called invalid.
        assert not valid_parents or "not valid" not in result.reason
        return
    body = result.child.body
    assert is_valid(body, limits)
    assert len(set(ids_of(body))) == len(body)


# Random bodies


@SETTINGS
@given(SEEDS, CONFIGS)
def test_random_bodies_are_valid_with_unique_ids(seed: int, config: VariationConfig) -> None:
    body = random_body(seed, config)
    assert is_valid(body, config.limits)
    assert len(set(ids_of(body))) == len(body)
    assert body.root.type is PartType.CORE
    assert {p.type for p in body.parts()} <= set(config.part_types) | {PartType.CORE}


def test_random_body_sizes_follow_n_12_5() -> None:
    sizes = [len(random_body(seed)) for seed in range(300)]
    assert 10.5 < float(np.mean(sizes)) < 13.5
    assert 3.5 < float(np.std(sizes)) < 6.0
    assert min(sizes) >= 3 and max(sizes) <= 30


def test_random_body_is_seeded_and_named_like_the_listings() -> None:
    a = random_body(np.random.default_rng(7))
    assert a == random_body(np.random.default_rng(7))
    assert a.root.id == "E0"
    assert all(p.id[0] == spec(p.type).code and p.id[1:].isdigit() for p in a.parts())
    assert random_body(7, target_parts=30) == random_body(7, target_parts=30)
    assert len(random_body(7, target_parts=30)) == 30


def test_random_genome_records_its_seed() -> None:
    g = random_genome(np.random.default_rng(3), name="x")
    assert g.lineage.seed is not None
    assert random_genome(g.lineage.seed, name="x") == g


def test_random_body_with_impossible_settings_says_why() -> None:
    config = VariationConfig(
        part_types=(PartType.ACTIVE_HINGE,), limits=Limits(min_parts=5, max_outputs=2)
    )
    with pytest.raises(ValueError, match="cannot grow"):
        random_body(0, config)
    with pytest.raises(ValueError, match="target_parts"):
        random_body(0, VariationConfig(), target_parts=31)


def test_config_rejects_bad_values() -> None:
    with pytest.raises(ValueError, match="p_swap_subtree"):
        VariationConfig(p_swap_subtree=1.5)
    with pytest.raises(ValueError, match="part_types"):
        VariationConfig(part_types=(PartType.CORE,))
    assert VariationConfig().p_duplicate_subtree == 0.1  # Table 3.1


# Reproduction: validity, determinism, heredity


@SETTINGS
@given(SEEDS, SEEDS, SEEDS, CONFIGS)
def test_children_are_valid_or_none_with_a_reason(
    sa: int, sb: int, seed: int, config: VariationConfig
) -> None:
    a = coloured(sa, "BLUE", config, "a")
    b = coloured(sb, "GREEN", config, "b")
    for result in (
        reproduce(a, b, seed, config),
        crossover(a, b, seed, config),
        mutate(a, seed, config),
    ):
        check_result(result, config.limits)


@SETTINGS
@given(bodies(max_parts=14), SEEDS)
def test_mutants_of_arbitrary_bodies_are_valid_or_refused(body: Body, seed: int) -> None:
    config = VariationConfig(
        part_types=ALL_TYPES, p_duplicate_subtree=0.5, p_swap_subtree=0.5, p_add_part=0.5
    )
    result = mutate(Genome(body), seed, config)
    check_result(result, config.limits, valid_parents=is_valid(body))
    if not is_valid(body):
        assert result.child is None and "not valid" in result.reason


@settings(max_examples=25, deadline=None)
@given(SEEDS, SEEDS, SEEDS)
def test_same_seed_same_child(sa: int, sb: int, seed: int) -> None:
    config = VariationConfig(p_remove_subtree=0.3, p_duplicate_subtree=0.3, p_swap_subtree=0.3)
    a, b = coloured(sa, "BLUE", config, "a"), coloured(sb, "GREEN", config, "b")
    first = reproduce(a, b, np.random.default_rng(seed), config)
    again = reproduce(a, b, np.random.default_rng(seed), config)
    assert first == again
    if first.child is not None:
        # The lineage's seed replays the child.
        assert first.child.lineage.seed is not None
        assert reproduce(a, b, first.child.lineage.seed, config) == first


@SETTINGS
@given(SEEDS, SEEDS, SEEDS)
def test_colours_show_where_every_part_came_from(sa: int, sb: int, seed: int) -> None:
    config = VariationConfig(
        p_remove_subtree=0.3, p_duplicate_subtree=0.3, p_swap_subtree=0.3, p_add_part=0.5
    )
    a, b = coloured(sa, "BLUE", config, "a"), coloured(sb, "GREEN", config, "b")
    result = reproduce(a, b, seed, replace(config, new_part_colour="RED"), child_name="kid")
    if result.child is None:
        return
    child = result.child
    assert child.name == "kid"
    assert child.body.root.colour == "WHITE"
    colours = Counter(p.colour for p in child.body.parts() if p is not child.body.root)
    assert set(colours) <= {"BLUE", "GREEN", "RED"}
    assert colours["RED"] == sum(op.startswith("add_part") for op in result.operations)
    assert child.lineage.parents == ("a", "b")
    assert child.lineage.generation == 1
    assert result.operations == child.lineage.operations
    assert result.operations[0].startswith("crossover: A.")


@SETTINGS
@given(SEEDS, SEEDS, SEEDS)
def test_crossover_puts_one_subtree_of_b_in_place_of_one_of_a(sa: int, sb: int, seed: int) -> None:
    config = VariationConfig()
    a, b = coloured(sa, "BLUE", config, "a"), coloured(sb, "GREEN", config, "b")
    result = crossover(a, b, seed, config)
    assert result.child is not None, result.reason
    child = result.child.body
    # The green parts are one subtree, shaped like a subtree of B.
    greens = [
        (path, part)
        for path, part, parent in child.paths()
        if part.colour == "GREEN" and (parent is None or parent.colour != "GREEN")
    ]
    assert len(greens) == 1
    path, moved = greens[0]
    assert shape(moved) in {shape(p) for p in b.body.parts()}
    # The rest is A with one subtree gone; A's parts keep their ids.
    blue_ids = {p.id for p in child.parts() if p.colour == "BLUE"}
    assert blue_ids <= set(ids_of(a.body))
    replaced = a.body.at(path)
    assert blue_ids == set(ids_of(a.body)) - set(ids_of(Body(replaced))) - {a.body.root.id}


def test_crossover_with_no_fitting_subtree_gives_no_child() -> None:
    # A has no servos; every subtree of B carries one, and the limits allow none.
    a = Genome(
        Body(
            Part(
                "E0",
                PartType.CORE,
                children=((0, chain("F0", PartType.FIXED_BRICK, 0, leaf("F1"))),),
            )
        )
    )
    legs = tuple((s, leaf(f"I{s}", PartType.ACTIVE_HINGE)) for s in range(4))
    b = Genome(Body(Part("E0", PartType.CORE, children=legs)))
    config = VariationConfig(limits=Limits(max_outputs=0, servo_channels=0))
    for result in (crossover(a, b, 1, config), reproduce(a, b, 1, config)):
        assert result.child is None
        assert "within the limits" in result.reason
        assert result.operations == ()


def test_crossover_with_a_bare_core_gives_no_child() -> None:
    core = Genome(Body(Part("E0", PartType.CORE)))
    spider = Genome(spider9())
    assert "nothing but its core" in crossover(core, spider, 0).reason
    assert "nothing but its core" in crossover(spider, core, 0).reason


def test_crossover_whose_every_swap_intersects_gives_no_child() -> None:
    # A: a brick ring that closes on the core when its last brick is a brick; B offers only
    # bricks at the one place the ring is open (max_tries keeps the search short).
    tail = leaf("F3")
    for k in (2, 1):
        tail = chain(f"F{k}", PartType.FIXED_BRICK, 1, tail)
    a_root = Part("E0", PartType.CORE, children=((0, chain("F0", PartType.FIXED_BRICK, 1, tail)),))
    ring = Body(a_root)
    assert not is_valid(ring)
    # Limits force the replacement to keep all 5 parts: only a leaf may replace a leaf.
    config = VariationConfig(limits=Limits(min_parts=5, max_parts=5), max_tries=5)
    b = Genome(Body(Part("E0", PartType.CORE, children=((2, leaf("F9")),))))
    result = crossover(Genome(ring), b, 0, config)
    assert result.child is None
    assert "intersect" in result.reason


def test_ids_from_b_stay_when_free_and_are_renamed_otherwise() -> None:
    a = Genome(spider9(), name="a")
    b = Genome(
        Body(
            Part(
                "E0",
                PartType.CORE,
                children=((0, chain("I0", PartType.ACTIVE_HINGE, 0, leaf("Z1"))),),
            )
        ),
        name="b",
    )
    result = crossover(a, b, 3, VariationConfig())
    assert result.child is not None
    ids = ids_of(result.child.body)
    assert len(set(ids)) == len(ids)
    assert "Z1" in ids  # free in the child: kept
    op = result.operations[0]
    assert op.startswith("crossover: A.")
    if "<- B.I0" in op:
        # I0 is taken by the spider's own hinge: the next number after the hinges kept.
        kept = [int(i[1:]) for i in ids if i.startswith("I") and i != "I0"]
        assert "I0->I" in op
        renamed = op.split("I0->")[1].rstrip(")")
        assert renamed in ids and int(renamed[1:]) == max(kept)


def test_id_allocator_continues_the_numbering() -> None:
    ids = IdAllocator(["E0", "F0", "F3", "I1", "Hip"])
    assert ids.fresh(PartType.FIXED_BRICK) == "F4"
    assert ids.fresh(PartType.ACTIVE_HINGE) == "I2"
    assert ids.fresh(PartType.PASSIVE_HINGE) == "H0"
    assert not ids.claim("F4") and ids.claim("F9")
    assert ids.fresh(PartType.FIXED_BRICK) == "F10"


# Each mutation on a small hand-made body


def small() -> Genome:
    """Core with a hinge + brick leg on slots 0 and 1 and a lone brick on slot 2 (6 parts)."""
    legs = (
        (0, chain("I0", PartType.ACTIVE_HINGE, 0, leaf("F0"), orientation=1)),
        (1, chain("I1", PartType.ACTIVE_HINGE, 0, leaf("F1"), orientation=1)),
        (2, leaf("F2")),
    )
    root = Part("E0", PartType.CORE, children=legs)
    body = Body(root)
    return Genome(Body(_paint(body.root, "BLUE")), name="small")


def _paint(part: Part, colour: str) -> Part:
    kids = tuple((s, _paint(c, colour)) for s, c in part.children)
    return Part(part.id, part.type, part.orientation, colour, part.params, kids)


def test_remove_subtree_removes_one_subtree() -> None:
    g = small()
    result = mutate(g, 0, replace(QUIET, p_remove_subtree=1.0))
    assert result.child is not None
    (op,) = result.operations
    assert op.startswith("remove_subtree: ")
    gone = op.split()[1]
    removed = set(ids_of(Body(g.body.part(gone))))
    assert set(ids_of(result.child.body)) == set(ids_of(g.body)) - removed


def test_remove_subtree_keeps_the_minimum_size() -> None:
    g = Genome(Body(Part("E0", PartType.CORE, children=((0, leaf("F0")), (1, leaf("F1"))))))
    result = mutate(g, 0, replace(QUIET, p_remove_subtree=1.0))
    assert result.child is not None and result.operations == ()
    assert len(result.child.body) == 3


def test_duplicate_subtree_copies_a_subtree_into_a_free_slot() -> None:
    g = small()
    for seed in range(10):
        result = mutate(g, seed, replace(QUIET, p_duplicate_subtree=1.0))
        assert result.child is not None
        if not result.operations:
            continue  # the copy would have intersected: skipped
        (op,) = result.operations
        assert op.startswith("duplicate_subtree: ")
        source = g.body.part(op.split()[1])
        child = result.child.body
        assert len(child) == len(g.body) + source.size()
        new = [p for p in child.parts() if p.id not in set(ids_of(g.body))]
        assert len(new) == source.size() and all(p.colour == "BLUE" for p in new)
        copy = child.part(op.split(" as ")[1].split()[0])
        assert shape(copy) == shape(source)
        return
    pytest.fail("no duplication in 10 seeds")


def test_swap_exchanges_two_unrelated_subtrees() -> None:
    g = small()
    result = mutate(g, 2, replace(QUIET, p_swap_subtree=1.0))
    assert result.child is not None
    (op,) = result.operations
    x, y = op.removeprefix("swap_subtree: ").split(" <-> ")
    before = {p.id: path for path, p, _ in g.body.paths()}
    after = {p.id: path for path, p, _ in result.child.body.paths()}
    assert after[x] == before[y] and after[y] == before[x]
    n = min(len(before[x]), len(before[y]))
    assert before[x][:n] != before[y][:n]  # neither inside the other
    # The same parts, each with its own subtree, only moved.
    assert {p.id: shape(p) for p in g.body.parts() if p.id not in {x, y, "E0"}}.keys() == {
        p.id for p in result.child.body.parts() if p.id not in {x, y, "E0"}
    }
    assert shape(result.child.body.part(x)) == shape(g.body.part(x))
    assert shape(result.child.body.part(y)) == shape(g.body.part(y))


def brainy() -> Genome:
    """small() with two hidden neurons on F0 and a few weights and params."""
    brain = RoboGenBrain(
        hidden=(("F0", "Sigmoid"), ("F0", "Oscillator"), ("F2", "Sigmoid")),
        weights=(("E0", 0, "F0", 0, 0.5), ("F0", 1, "I0", 0, -1.0), ("F0", 0, "I1", 0, 0.25)),
        params=(("F0", 0, None, (0.1,)), ("F0", 1, "Oscillator", (1.0, 0.0, 1.0))),
    )
    return replace(small(), robogen_brain=brain)


def test_remove_hidden_neuron_takes_its_weights_and_shifts_io_ids() -> None:
    g = brainy()
    config = replace(QUIET, p_remove_hidden_neuron=1.0)
    for seed in range(50):
        result = mutate(g, seed, config)
        if result.operations == ("remove_hidden_neuron: Sigmoid on F0",):
            break
    else:
        pytest.fail("F0's first hidden neuron never chosen")
    assert result.child is not None
    brain = result.child.robogen_brain
    assert brain is not None
    assert brain.hidden == (("F0", "Oscillator"), ("F2", "Sigmoid"))
    # F0's io 0 went; its io 1 (the oscillator) is now io 0.
    assert brain.weights == (("F0", 0, "I0", 0, -1.0),)
    assert brain.params == (("F0", 0, "Oscillator", (1.0, 0.0, 1.0)),)


def test_remove_neural_connection_removes_one_weight() -> None:
    g = brainy()
    result = mutate(g, 5, replace(QUIET, p_remove_neural_connection=1.0))
    assert result.child is not None and result.child.robogen_brain is not None
    assert g.robogen_brain is not None
    (op,) = result.operations
    assert op.startswith("remove_neural_connection: ")
    left = result.child.robogen_brain.weights
    assert len(left) == 2 and set(left) < set(g.robogen_brain.weights)


def test_removing_a_subtree_drops_its_neurons() -> None:
    g = brainy()
    for seed in range(50):
        result = mutate(g, seed, replace(QUIET, p_remove_subtree=1.0))
        if result.operations and result.operations[0].startswith("remove_subtree: I0"):
            break
    else:
        pytest.fail("I0 never removed")
    assert result.child is not None and result.child.robogen_brain is not None
    brain = result.child.robogen_brain
    assert brain.hidden == (("F2", "Sigmoid"),)
    assert brain.weights == () and brain.params == ()


def test_crossover_carries_b_neurons_with_b_parts() -> None:
    a, b = brainy(), brainy()
    for seed in range(100):
        result = crossover(a, b, seed, VariationConfig())
        assert result.child is not None
        brain = result.child.robogen_brain
        assert brain is not None
        present = set(ids_of(result.child.body))
        assert {h[0] for h in brain.hidden} <= present
        assert {w[0] for w in brain.weights} | {w[2] for w in brain.weights} <= present
        assert {p[0] for p in brain.params} <= present
        if "renamed F0->" in result.operations[0]:
            new = result.operations[0].split("renamed F0->")[1].split(",")[0].rstrip(")")
            assert (new, "Oscillator") in brain.hidden
            return
    pytest.fail("B's F0 never moved under a new id")


def test_parameter_mutation_stays_in_range_and_is_recorded() -> None:
    bar = Part("B0", PartType.PARAMETRIC_JOINT, 0, "BLUE", (0.05, 0.0, 0.0))
    g = Genome(Body(Part("E0", PartType.CORE, children=((0, bar), (1, leaf("F0"))))))
    result = mutate(g, 1, replace(QUIET, p_mutate_parameter=1.0, sigma_parameter=0.2))
    assert result.child is not None
    new = result.child.body.part("B0").params
    assert new != bar.params
    for value, p in zip(new, spec(PartType.PARAMETRIC_JOINT).params, strict=True):
        assert p.low <= value <= p.high
    assert [op.split()[2] for op in result.operations] == ["length", "tilt", "rotation"]


def test_orientation_mutation_turns_parts() -> None:
    g = Genome(
        Body(
            Part(
                "E0",
                PartType.CORE,
                children=((0, chain("I0", PartType.ACTIVE_HINGE, 0, leaf("F0"))),),
            )
        )
    )
    result = mutate(g, 4, replace(QUIET, p_mutate_orientation=1.0))
    assert result.child is not None
    turned = result.child.body
    assert turned.part("I0").orientation != 0 and turned.part("F0").orientation != 0
    assert all(op.startswith("mutate_orientation: ") for op in result.operations)


def test_add_part_attaches_a_new_random_part() -> None:
    g = small()
    result = mutate(g, 0, replace(QUIET, p_add_part=1.0))
    assert result.child is not None
    (op,) = result.operations
    assert op.startswith("add_part: ")
    new = [p for p in result.child.body.parts() if p.colour == "RED"]
    assert len(new) == 1 and new[0].id not in ids_of(g.body)
    assert len(result.child.body) == len(g.body) + 1


def test_add_part_balances_subtree_removal_on_average() -> None:
    # The thesis's rule: add as many parts as removal takes away on average (minus duplication).
    config = replace(QUIET, p_remove_subtree=0.5, p_add_part=None)
    parent = Genome(random_body(11, target_parts=12))
    changes = []
    for seed in range(400):
        result = mutate(parent, seed, config)
        assert result.child is not None
        changes.append(len(result.child.body) - len(parent.body))
    assert any(c < 0 for c in changes) and any(c > 0 for c in changes)
    assert abs(float(np.mean(changes))) < 0.5
    # With the Table 3.1 values duplication (0.1) outweighs removal (0.05): nothing is added.
    plain = replace(QUIET, p_remove_subtree=0.05, p_duplicate_subtree=0.1, p_add_part=None)
    for seed in range(50):
        result = mutate(parent, seed, plain)
        assert not any(op.startswith("add_part") for op in result.operations)


def test_mutate_refuses_an_invalid_parent() -> None:
    result = mutate(Genome(spider9()), 0, VariationConfig(limits=Limits(max_parts=5)))
    assert result.child is None and "not valid" in result.reason
    too_many = RoboGenBrain(hidden=tuple(("F0", "Sigmoid") for _ in range(11)))
    result = mutate(replace(small(), robogen_brain=too_many), 0)
    assert result.child is None and "hidden neurons" in result.reason


def test_mutate_lineage_names_the_one_parent() -> None:
    g = replace(small(), lineage=replace(small().lineage, generation=4))
    result = mutate(g, 9, VariationConfig())
    assert result.child is not None
    assert result.child.lineage.parents == ("small",)
    assert result.child.lineage.generation == 5
    assert result.child.lineage.seed == 9
    assert math.isfinite(float(len(result.child.body)))
