"""The fixed brick: a shell with connector plates on its four sides, open underneath."""

from __future__ import annotations

from genome.parts import PartType, spec
from hardware.cad.connector import (
    box_inside,
    cable_hole_fits,
    face_holes,
    fitting_directions,
    parent_face,
    slot_face,
)
from hardware.cad.dims import PLATE, WALL, box_mm
from hardware.cad.model import UPSIDE_DOWN, PartGeometry, Piece
from hardware.cad.solids import box


def fixed_brick() -> PartGeometry:
    """The brick, printed top down so the open underside faces up (no supports)."""
    t = PartType.FIXED_BRICK
    x, y, z = box_mm(t)
    inside = box_inside((x, y, z))
    solid = box((-x / 2, -y / 2, -z / 2), (x / 2, y / 2, z / 2))
    # The screws' heads and nuts are reached through the open underside.
    solid = solid - box(
        (-x / 2 + PLATE, -y / 2 + PLATE, -z / 2 - 1), (x / 2 - PLATE, y / 2 - PLATE, z / 2 - WALL)
    )
    pf = parent_face(t)
    parent_dirs = fitting_directions(pf, inside)
    solid = solid - face_holes(pf, parent_dirs, pilot=False, cable=cable_hole_fits(pf, inside))
    slots = {}
    for s in spec(t).child_slots:
        face = slot_face(t, s)
        dirs = fitting_directions(face, inside)
        slots[s] = dirs
        solid = solid - face_holes(face, dirs, pilot=True, cable=cable_hole_fits(face, inside))
    piece = Piece("FixedBrick", solid, UPSIDE_DOWN, "top down on the bed, no supports")
    return PartGeometry(t, (), (piece,), parent_dirs, slots)
