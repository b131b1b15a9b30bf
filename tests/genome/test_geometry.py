"""Rest-pose geometry: part placement, hinge axes, grid coordinates, self-intersection."""

from __future__ import annotations

import math

import numpy as np

from genome.body import Body, Part
from genome.geometry import bounding_box, hinge_coordinates, hinge_positions, intersections, poses
from genome.parts import PartType, spec
from genome.validation import Limits, body_errors
from tests.genome.bodies import brick_ring, chain, leaf, spider9

CORE_X = spec(PartType.CORE).size[0]
HINGE_X = spec(PartType.ACTIVE_HINGE).size[0]
BRICK_X = spec(PartType.FIXED_BRICK).size[0]


def test_parts_sit_face_to_face_along_the_slot_normal() -> None:
    by_id = {p.part_id: p for p in poses(spider9())}
    # Slot 1 is the core's right face (+x): hinge centre half a hinge beyond the face.
    assert np.allclose(by_id["I1"].position, [CORE_X / 2 + HINGE_X / 2, 0, 0])
    assert np.allclose(by_id["F1"].position, [CORE_X / 2 + HINGE_X + BRICK_X / 2, 0, 0])
    # Slot 2 is the front face (-y).
    assert np.allclose(by_id["F2"].position, [0, -(CORE_X / 2 + HINGE_X + BRICK_X / 2), 0])
    for pose in by_id.values():
        r = pose.rotation
        assert np.allclose(r.T @ r, np.eye(3)) and math.isclose(np.linalg.det(r), 1.0)


def test_orientation_turns_the_hinge_axis_about_the_slot_normal() -> None:
    by_id = {p.part_id: p for p in poses(spider9())}
    # Front face (vertical tangent), orientation 0: axis horizontal across the limb (a lift).
    _, front = by_id["I2"].joint_axis()
    # Side face (horizontal tangent, as in RoboGen) turned by orientation 1: the same lift.
    _, side = by_id["I0"].joint_axis()
    assert np.allclose(np.abs(front), [1, 0, 0])
    assert np.allclose(np.abs(side), [0, 1, 0])
    # Unturned on a side face, the axis is vertical (the limb swings).
    swing = Body(Part("E0", PartType.CORE, 0, None, (), ((1, leaf("I9", PartType.ACTIVE_HINGE)),)))
    _, vertical = poses(swing)[1].joint_axis()
    assert np.allclose(np.abs(vertical), [0, 0, 1])
    point, _ = by_id["I1"].joint_axis()
    assert math.isclose(float(point[0]), CORE_X / 2 + spec(PartType.ACTIVE_HINGE).axis_offset)


def test_grid_coordinates_and_metric_hinge_positions() -> None:
    assert hinge_coordinates(spider9()) == {
        "I0": (-1, 0),
        "I1": (1, 0),
        "I2": (0, -1),
        "I3": (0, 1),
    }
    x, y = hinge_positions(spider9())["I1"]
    assert x > CORE_X / 2 and y == 0.0


def test_bounding_box_of_spider() -> None:
    lo, hi = bounding_box(spider9())
    reach = CORE_X / 2 + HINGE_X + BRICK_X
    assert np.allclose(lo, [-reach, -reach, -spec(PartType.CORE).size[2] / 2])
    assert np.allclose(hi, [reach, reach, spec(PartType.CORE).size[2] / 2])


def test_self_intersection_is_found_and_named() -> None:
    found = intersections(brick_ring())
    assert ("E0", "F2") in found
    errors = body_errors(brick_ring())
    assert any(e.part_id == "E0" and "F2" in e.message for e in errors)
    assert intersections(spider9()) == []


def test_tilted_parametric_joint_uses_exact_box_test() -> None:
    # A bar tilted 90 degrees up ends above its own start: its child points up.
    bar = Part(
        "B0",
        PartType.PARAMETRIC_JOINT,
        0,
        None,
        (0.05, math.pi / 2, 0.0),
        ((0, leaf("F0")),),
    )
    body = Body(Part("E0", PartType.CORE, 0, None, (), ((2, bar),)))
    by_id = {p.part_id: p for p in poses(body)}
    assert by_id["F0"].position[2] > 0.02
    assert body_errors(body) == []


def test_limits_are_enforced() -> None:
    body = spider9()
    assert body_errors(body, Limits(servo_channels=3))[0].message.startswith("4 servos")
    assert "maximum" in body_errors(body, Limits(max_parts=8))[0].message
    tiny = Body(Part("E0", PartType.CORE))
    assert "minimum" in body_errors(tiny)[0].message


def test_structural_errors_name_the_part() -> None:
    bad_slot = Body(
        Part(
            "E0",
            PartType.CORE,
            0,
            None,
            (),
            ((0, chain("I0", PartType.ACTIVE_HINGE, 2, leaf("F0"))),),
        )
    )
    errors = body_errors(bad_slot)
    assert errors and errors[0].part_id == "F0" and "no slot 2" in errors[0].message
    not_core = Body(leaf("F0"))
    assert "root must be a CoreComponent" in body_errors(not_core)[0].message
