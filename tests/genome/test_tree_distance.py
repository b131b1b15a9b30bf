"""Tree edit distance: hand-counted edits on small bodies, and the metric properties."""

from __future__ import annotations

import zss
from hypothesis import given, settings

from genome.body import Body, Part
from genome.parts import PartType
from genome.tree_distance import tree_edit_distance
from tests.genome.random_trees import bodies

CORE, BRICK, HINGE, TOUCH = (
    PartType.CORE,
    PartType.FIXED_BRICK,
    PartType.ACTIVE_HINGE,
    PartType.TOUCH_SENSOR,
)


def part(part_id: str, kind: PartType, *children: tuple[int, Part], orientation: int = 0) -> Part:
    """A part with children given as (slot, part)."""
    return Part(part_id, kind, orientation, None, (), tuple(children))


def spider9(prefix: str = "", orientation: int = 0) -> Body:
    """Core + 4 x (ActiveHinge + FixedBrick)."""
    legs = [
        (
            s,
            part(
                f"{prefix}I{s}", HINGE, (0, part(f"{prefix}F{s}", BRICK)), orientation=orientation
            ),
        )
        for s in range(4)
    ]
    return Body(part(f"{prefix}E", CORE, *legs))


def snake5() -> Body:
    """Core, then hinge, brick, hinge, brick in a line from slot 1."""
    tail = part("F2", BRICK)
    return Body(
        part(
            "E",
            CORE,
            (1, part("I1", HINGE, (0, part("F1", BRICK, (0, part("I2", HINGE, (0, tail))))))),
        )
    )


def test_equal_trees_are_at_distance_0_whatever_ids_and_orientations() -> None:
    assert tree_edit_distance(spider9(), spider9()) == 0
    # Only type and slot count: other ids, orientations and colours are the same tree.
    assert tree_edit_distance(spider9(), spider9(prefix="x", orientation=2)) == 0


def test_the_distance_is_an_int() -> None:
    assert type(tree_edit_distance(spider9(), snake5())) is int


def test_one_extra_leaf_costs_1() -> None:
    a = Body(part("E", CORE, (1, part("F", BRICK))))
    b = Body(part("E", CORE, (1, part("F", BRICK, (0, part("I", HINGE))))))
    assert tree_edit_distance(a, b) == 1
    assert tree_edit_distance(Body(part("E", CORE)), a) == 1


def test_changing_a_type_costs_1() -> None:
    a = Body(part("E", CORE, (1, part("F", BRICK))))
    b = Body(part("E", CORE, (1, part("I", HINGE))))
    assert tree_edit_distance(a, b) == 1


def test_moving_to_another_slot_costs_1_even_for_a_subtree() -> None:
    leaf0 = Body(part("E", CORE, (0, part("F", BRICK))))
    leaf1 = Body(part("E", CORE, (1, part("F", BRICK))))
    assert tree_edit_distance(leaf0, leaf1) == 1
    # Moving a whole leg (hinge + brick) from slot 0 to slot 2 relabels only the hinge.
    leg = part("I", HINGE, (0, part("F", BRICK)))
    assert tree_edit_distance(Body(part("E", CORE, (0, leg))), Body(part("E", CORE, (2, leg)))) == 1


def test_new_type_and_new_slot_costs_2() -> None:
    # Relabel (type 1 + slot 1) or remove + add (1 + 1): both 2.
    a = Body(part("E", CORE, (0, part("F", BRICK))))
    b = Body(part("E", CORE, (3, part("T", TOUCH))))
    assert tree_edit_distance(a, b) == 2


def test_spider9_to_snake5_is_8() -> None:
    # The snake's 5 nodes lie on one root path, so a mapping can keep at most the core and one
    # leg (3 nodes: E, I1, F1, all with equal labels). Cost = 9 - 3 removals + 5 - 3 insertions
    # = 8, and any mapping with k <= 3 kept nodes costs at least 14 - 2k >= 8.
    assert tree_edit_distance(spider9(), snake5()) == 8
    assert tree_edit_distance(snake5(), spider9()) == 8


def test_sibling_order_follows_the_slots() -> None:
    # Children given out of slot order are the same tree.
    shuffled = Body(Part("E", CORE, 0, None, (), tuple(reversed(spider9().root.children))))
    assert tree_edit_distance(shuffled, spider9()) == 0


@settings(max_examples=100, deadline=None)
@given(bodies(), bodies())
def test_symmetric_and_bounded_by_the_sizes(a: Body, b: Body) -> None:
    d = tree_edit_distance(a, b)
    assert d == tree_edit_distance(b, a)
    # At least the size difference; at most removing and re-adding every non-core part.
    assert abs(len(a) - len(b)) <= d <= len(a) + len(b) - 2
    assert (d == 0) == (_shape(a.root) == _shape(b.root))


@settings(max_examples=100, deadline=None)
@given(bodies(), bodies(), bodies())
def test_triangle_inequality(a: Body, b: Body, c: Body) -> None:
    ab, bc, ac = tree_edit_distance(a, b), tree_edit_distance(b, c), tree_edit_distance(a, c)
    assert ac <= ab + bc


@given(bodies())
def test_a_body_is_at_distance_0_from_itself(a: Body) -> None:
    assert tree_edit_distance(a, a) == 0


def _shape(p: Part) -> tuple[object, ...]:
    """Type and slot-ordered children: what the distance compares."""
    return (p.type, tuple((s, _shape(c)) for s, c in sorted(p.children, key=lambda sc: sc[0])))


class _RefNode:
    """A node for the zss reference implementation."""

    def __init__(self, label: tuple[PartType, int | None], children: list[_RefNode]) -> None:
        self.label = label
        self.children = children


def _reference_tree(p: Part, slot: int | None = None) -> _RefNode:
    kids = [_reference_tree(c, s) for s, c in sorted(p.children, key=lambda sc: sc[0])]
    return _RefNode((p.type, slot), kids)


def _reference(a: Body, b: Body) -> int:
    """The same costs through the zss package (the thesis's Zhang-Shasha implementation)."""

    def relabel(x: _RefNode, y: _RefNode) -> int:
        return int(x.label[0] is not y.label[0]) + int(x.label[1] != y.label[1])

    distance = zss.distance(
        _reference_tree(a.root),
        _reference_tree(b.root),
        lambda node: node.children,
        insert_cost=lambda node: 1,
        remove_cost=lambda node: 1,
        update_cost=relabel,
    )
    return round(float(distance))


@settings(max_examples=150, deadline=None)
@given(bodies(), bodies())
def test_agrees_with_the_zss_reference(a: Body, b: Body) -> None:
    assert tree_edit_distance(a, b) == _reference(a, b)
