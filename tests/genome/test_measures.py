"""Morphological descriptors against values worked out by hand (m = number of parts)."""

from __future__ import annotations

import math
from dataclasses import astuple

import pytest
from hypothesis import given, settings

from genome.body import Body, BodyError, Part
from genome.geometry import poses
from genome.measures import Descriptors, descriptors, max_limb_modules, measure
from genome.parts import PartType
from genome.validation import Limits
from tests.genome.random_trees import bodies

CORE, BRICK, HINGE, PASSIVE, TOUCH = (
    PartType.CORE,
    PartType.FIXED_BRICK,
    PartType.ACTIVE_HINGE,
    PartType.PASSIVE_HINGE,
    PartType.TOUCH_SENSOR,
)


def part(part_id: str, kind: PartType, *children: tuple[int, Part], orientation: int = 0) -> Part:
    """A part with children given as (slot, part)."""
    return Part(part_id, kind, orientation, None, (), tuple(children))


def core_and_two() -> Body:
    """Core, a brick on its right (slot 1, cell (1, 0)), a hinge on its left (slot 0, (-1, 0))."""
    return Body(part("E", CORE, (0, part("I", HINGE)), (1, part("F", BRICK))))


def spider9() -> Body:
    """Thesis spider9: core + 4 x (ActiveHinge + FixedBrick), one leg per core face."""
    legs = [
        (s, part(f"I{s}", HINGE, (0, part(f"F{s}", BRICK)), orientation=s % 2)) for s in range(4)
    ]
    return Body(part("E", CORE, *legs))


def snake5() -> Body:
    """Core, then hinge, brick, hinge, brick in a straight line to the right (cells x = 1..4)."""
    tail = part("F2", BRICK)
    chain = part("I1", HINGE, (0, part("F1", BRICK, (0, part("I2", HINGE, (0, tail))))))
    return Body(part("E", CORE, (1, chain)))


def asymmetric8() -> Body:
    """A lopsided body (the cells are checked in the first test below).

    E (0,0); slot 0: touch sensor T (-1,0); slot 1: brick Fa (1,0) with all three slots used:
    0 -> hinge Ia (2,0), 1 -> brick Fb (1,1), 2 -> brick Fc (1,-1) -> hinge Id (1,-2) ->
    brick Fe (1,-3).
    """
    fc = part("Fc", BRICK, (0, part("Id", HINGE, (0, part("Fe", BRICK)))))
    # Orientation 1 on the core's side face turns the brick's side slots horizontal.
    fa = part("Fa", BRICK, (0, part("Ia", HINGE)), (1, part("Fb", BRICK)), (2, fc), orientation=1)
    return Body(part("E", CORE, (0, part("T", TOUCH)), (1, fa)))


def stacked3() -> Body:
    """A brick turned half (orientation 2) on the core's right: its side slot 1 points up,
    so brick Fb sits in the same grid cell (1, 0) as Fa."""
    return Body(part("E", CORE, (1, part("Fa", BRICK, (1, part("Fb", BRICK)), orientation=2))))


def close(a: Descriptors, b: Descriptors) -> bool:
    return all(
        math.isclose(x, y, abs_tol=1e-12) for x, y in zip(astuple(a), astuple(b), strict=True)
    )


def test_grid_cells_of_the_hand_built_bodies() -> None:
    cells = {p.part_id: p.grid for p in poses(asymmetric8())}
    assert cells == {
        "E": (0, 0),
        "T": (-1, 0),
        "Fa": (1, 0),
        "Ia": (2, 0),
        "Fb": (1, 1),
        "Fc": (1, -1),
        "Id": (1, -2),
        "Fe": (1, -3),
    }
    assert {p.part_id: p.grid for p in poses(stacked3())} == {
        "E": (0, 0),
        "Fa": (1, 0),
        "Fb": (1, 0),
    }


def test_core_alone() -> None:
    # m = 1: branching needs m >= 5, l_max = m - 1 = 0, length and joints need m >= 3;
    # one cell of a 1 x 1 box; nothing off either spine, so both mirror ratios are 0.
    assert close(descriptors(Body(part("E", CORE))), Descriptors(0, 0, 0, 1, 0, 1, 0, 1 / 30))


def test_core_and_two_parts() -> None:
    # m = 3. branching: m < 5 -> 0.
    # limbs: the brick and the hinge are leaves, l = 2; m < 6 -> l_max = m - 1 = 2 -> 1.
    # length of limbs: nobody has exactly 2 faces attached, e = 0, e_max = m - 2 = 1 -> 0.
    # coverage: cells x = -1..1, y = 0 -> 3 x 1 box, 3 cells -> 3 / 3 = 1.
    # joints: the hinge has no child, j = 0 -> 0.   proportion: 1 / 3.
    # symmetry: all parts on the spine y = 0 -> z_h = 0; about x = 0 the hinge (-1,0) and the
    # brick (1,0) mirror each other: 2 matched / 2 compared -> z_v = 1; Z = 1.
    # size: 3 / 30.
    expected = Descriptors(0, 1, 0, 1, 0, 1 / 3, 1, 3 / 30)
    assert close(descriptors(core_and_two()), expected)


def test_spider9() -> None:
    # m = 9. branching: the core has 4 faces attached, b = 1; b_max = floor(7 / 3) = 2 -> 1/2.
    # limbs: the 4 feet, l = 4; l_max = 2 floor(3 / 3) + 3 mod 3 + 4 = 6 -> 4/6.
    # length of limbs: the 4 hinges have 2 faces attached, e = 4; e_max = 7 -> 4/7.
    # coverage: cells x, y = -2..2 -> 5 x 5 = 25 cells, 9 used -> 9/25.
    # joints: every hinge joins the core to a brick, j = 4; j_max = floor(8 / 2) = 4 -> 1.
    # proportion: 5 / 5.  symmetry: every leg mirrors the opposite one -> 1.  size: 9/30.
    expected = Descriptors(1 / 2, 4 / 6, 4 / 7, 9 / 25, 1, 1, 1, 9 / 30)
    assert close(descriptors(spider9()), expected)


def test_snake5() -> None:
    # m = 5. branching: b = 0, b_max = floor(3 / 3) = 1 -> 0.
    # limbs: only the last brick, l = 1; m < 6 -> l_max = 4 -> 1/4.
    # length of limbs: I1, F1, I2 have one child each, e = 3; e_max = 3 -> 1.
    # coverage: 5 cells in a 5 x 1 box -> 1.
    # joints: I1 (core - brick) and I2 (brick - brick), j = 2; j_max = floor(4 / 2) = 2 -> 1.
    # proportion: 1/5.  symmetry: all on y = 0 -> z_h = 0; the 4 parts right of x = 0 have no
    # mirror -> z_v = 0/4; Z = 0.  size: 5/30.
    expected = Descriptors(0, 1 / 4, 1, 1, 1, 1 / 5, 0, 5 / 30)
    assert close(descriptors(snake5()), expected)


def test_asymmetric8() -> None:
    # m = 8. branching: Fa has parent + 3 children = 4 faces, the core only 2; b = 1;
    #   b_max = floor(6 / 3) = 2 -> 1/2.
    # limbs: leaves T, Ia, Fb, Fe, l = 4; l_max = 2 floor(2 / 3) + 2 mod 3 + 4 = 6 -> 4/6.
    # length of limbs: Fc and Id have exactly one child, e = 2; e_max = 6 -> 2/6.
    # coverage: x = -1..2 (width 4), y = -3..1 (length 5): 8 cells / 20 -> 2/5.
    # joints: Id joins brick Fc to brick Fe; Ia has no child: j = 1; j_max = floor(7/2) = 3 -> 1/3.
    # proportion: 4 / 5.
    # symmetry about y = 0: off the spine Fb (1,1), Fc (1,-1), Id (1,-2), Fe (1,-3): q = 4;
    #   Fb and Fc mirror each other, o = 2 -> z_h = 1/2.
    #   about x = 0: the 7 parts other than the core are off it, q = 7; only Fa (1,0) and
    #   T (-1,0) match, o = 2 -> z_v = 2/7.  Z = max = 1/2.
    # size: 8/30.
    expected = Descriptors(1 / 2, 4 / 6, 2 / 6, 2 / 5, 1 / 3, 4 / 5, 1 / 2, 8 / 30)
    assert close(descriptors(asymmetric8()), expected)
    values = measure(asymmetric8())
    assert values["symmetry_horizontal"] == 0.5
    assert math.isclose(values["symmetry_vertical"], 2 / 7)


def test_stacked_parts_share_a_cell() -> None:
    # m = 3, two bricks in cell (1, 0): width 2, length 1, 2 occupied cells -> coverage
    # 2/2 = 1 (m / area would be 3/2). Fa has 2 faces attached (e = 1, e_max = 1), Fb is the
    # only limb (l = 1, l_max = 2). Both bricks are right of x = 0 with an empty mirror cell.
    expected = Descriptors(0, 1 / 2, 1, 1, 0, 1 / 2, 0, 3 / 30)
    assert close(descriptors(stacked3()), expected)


def test_only_hinges_between_rigid_parts_are_effective_joints() -> None:
    # Passive hinge core -> brick counts; active hinge core -> touch sensor does not.
    # m = 5, j = 1, j_max = floor(4 / 2) = 2 -> 1/2.
    body = Body(
        part(
            "E",
            CORE,
            (0, part("I", HINGE, (0, part("T", TOUCH)))),
            (1, part("H", PASSIVE, (0, part("F", BRICK)))),
        )
    )
    assert descriptors(body).joints == 0.5
    assert measure(body)["effective_joints"] == 1


def test_measure_counts_of_spider9() -> None:
    values = measure(spider9())
    assert {k: values[k] for k in ("parts", "bricks", "active_hinges", "passive_hinges")} == {
        "parts": 9,
        "bricks": 4,
        "active_hinges": 4,
        "passive_hinges": 0,
    }
    # The core's IMU gives 6 inputs; one output per servo; legs are 2 parts deep.
    assert (values["sensors"], values["inputs"], values["outputs"], values["depth"]) == (0, 6, 4, 2)
    assert (values["width_cells"], values["length_cells"], values["occupied_cells"]) == (5, 5, 9)
    assert values["branching"] == 0.5 and values["joints"] == 1.0
    assert set(values) >= {
        "branching",
        "limbs",
        "length_of_limbs",
        "coverage",
        "joints",
        "proportion",
        "symmetry",
        "size",
    }


def test_size_is_relative_to_the_limits() -> None:
    assert descriptors(spider9(), Limits(max_parts=50)).size == 9 / 50
    assert measure(spider9(), Limits(max_parts=50))["size"] == 9 / 50


def test_a_broken_tree_is_a_body_error_naming_the_part() -> None:
    # A hinge has only child slot 0.
    body = Body(part("E", CORE, (1, part("I", HINGE, (2, part("F", BRICK))))))
    with pytest.raises(BodyError) as caught:
        descriptors(body)
    assert caught.value.part_id == "F" and "slot 2" in str(caught.value)


@pytest.mark.parametrize(
    ("m", "expected"), [(1, 0), (2, 1), (5, 4), (6, 4), (7, 5), (8, 6), (9, 6), (11, 8)]
)
def test_max_limbs(m: int, expected: int) -> None:
    # m >= 6: 2 floor((m-6)/3) + (m-6) mod 3 + 4, e.g. m = 11: 2*1 + 2 + 4 = 8.
    assert max_limb_modules(m) == expected


@settings(max_examples=150, deadline=None)
@given(bodies(max_parts=30))
def test_every_descriptor_is_a_ratio_in_0_1(body: Body) -> None:
    d = descriptors(body)
    for name, value in zip(Descriptors.__dataclass_fields__, astuple(d), strict=True):
        assert 0.0 <= value <= 1.0, name
