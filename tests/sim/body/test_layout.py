"""Body layout: fused rigid links, split hinges, catalogue masses and inertia."""

from __future__ import annotations

import numpy as np
import pytest

from genome.formats import read_zoo
from genome.parts import MG90S, PartType, spec
from genome.variation import random_genome
from sim.body.layout import body_layout, box_inertia


@pytest.mark.parametrize("name", ["spider9", "gecko7", "snake5", "listing-child"])
def test_mass_and_links_follow_the_catalogue(name: str) -> None:
    body = read_zoo(name).body
    layout = body_layout(body)
    catalogue = sum(spec(p.type).mass_kg for p in body.parts())
    assert layout.mass == pytest.approx(catalogue)
    joints = body.count(PartType.ACTIVE_HINGE) + body.count(PartType.PASSIVE_HINGE)
    assert len(layout.links) == 1 + joints
    hinge_ids = [p.id for p in body.active_hinges()]
    assert [link.joint.part_id for link in layout.active_links() if link.joint] == hinge_ids
    for link in layout.links:
        assert np.all(link.principal_inertia > 0)
        assert np.linalg.det(link.principal_axes) == pytest.approx(1.0)
        assert (link.parent < link.index) or link.index == 0


def test_active_hinge_splits_at_its_axis_with_the_servo_on_the_parent_side() -> None:
    layout = body_layout(read_zoo("spider9").body)
    hinge = spec(PartType.ACTIVE_HINGE)
    child = layout.links[1]
    assert child.joint is not None and child.joint.active
    halves = {
        b.half: b for link in layout.links for b in link.boxes if b.part_id == child.joint.part_id
    }
    assert halves["parent"].size[0] == pytest.approx(hinge.axis_offset)
    assert halves["child"].size[0] == pytest.approx(hinge.size[0] - hinge.axis_offset)
    assert halves["parent"].mass + halves["child"].mass == pytest.approx(hinge.mass_kg)
    assert halves["parent"].mass > MG90S.mass_kg
    # The child link's frame is on the hinge axis, where the two halves meet.
    parent_face = (
        halves["child"].centre - halves["child"].rotation[:, 0] * halves["child"].size[0] / 2
    )
    assert np.allclose(parent_face, child.origin)
    assert child.joint.torque_nm == MG90S.torque_nm
    assert child.joint.upper == pytest.approx(MG90S.range_rad)


def test_fused_inertia_matches_one_box_when_a_link_is_one_box() -> None:
    layout = body_layout(read_zoo("snake5").body)
    tip = layout.links[-1]
    if len(tip.boxes) == 1:
        box = tip.boxes[0]
        expected = np.sort(np.diag(box_inertia(box.size, box.mass)))
        assert np.allclose(np.sort(tip.principal_inertia), expected)
    total = sum(len(link.boxes) for link in layout.links)
    assert total == len(read_zoo("snake5").body) + len(layout.links) - 1


def test_random_bodies_lay_out() -> None:
    for seed in range(30):
        body = random_genome(seed).body
        layout = body_layout(body)
        assert layout.mass == pytest.approx(sum(spec(p.type).mass_kg for p in body.parts()))
        assert layout.lowest_point() < 0
