"""Sensor holders: open cups on a connector plate, the sensor facing out (+x)."""

from __future__ import annotations

from genome.parts import PartType
from hardware.cad.connector import (
    box_inside,
    cable_hole_fits,
    face_holes,
    fitting_directions,
    parent_face,
)
from hardware.cad.dims import (
    MICROSWITCH,
    PLATE,
    SCREW_HEAD_D,
    SCREW_PITCH_RADIUS,
    SENSOR_WALL,
    box_mm,
)
from hardware.cad.model import PARENT_FACE_DOWN, PartGeometry, Piece
from hardware.cad.solids import Solid, box


def _cup(part_type: PartType) -> tuple[Solid, frozenset[int]]:
    x, y, z = box_mm(part_type)
    inside = box_inside((x, y, z))
    cup = box((-x / 2, -y / 2, -z / 2), (x / 2, y / 2, z / 2))
    cup = cup - box(
        (-x / 2 + PLATE, -y / 2 + SENSOR_WALL, -z / 2 + SENSOR_WALL),
        (x / 2 + 1, y / 2 - SENSOR_WALL, z / 2 - SENSOR_WALL),
    )
    pf = parent_face(part_type)
    dirs = fitting_directions(pf, inside)
    if min(y, z) / 2 - SENSOR_WALL < SCREW_PITCH_RADIUS + SCREW_HEAD_D / 2:
        raise ValueError(f"{part_type.value}: the screw heads do not fit inside the cup")
    return cup - face_holes(pf, dirs, pilot=False, cable=cable_hole_fits(pf, inside)), dirs


def touch_sensor() -> PartGeometry:
    """Holder for two micro switches side by side (the two binary inputs)."""
    t = PartType.TOUCH_SENSOR
    x, y, z = box_mm(t)
    length, width, height = MICROSWITCH
    if 2 * width > y - 2 * SENSOR_WALL or length > z - 2 * SENSOR_WALL or height > x - PLATE + 2:
        raise ValueError("touch sensor: two micro switches do not fit the holder")
    cup, dirs = _cup(t)
    piece = Piece("TouchSensorHolder", cup, PARENT_FACE_DOWN, "plate down, no supports")
    return PartGeometry(t, (), (piece,), dirs, {})


def light_sensor() -> PartGeometry:
    """Holder for a light sensor board (BH1750 breakout or a photocell)."""
    t = PartType.LIGHT_SENSOR
    cup, dirs = _cup(t)
    piece = Piece("LightSensorHolder", cup, PARENT_FACE_DOWN, "plate down, no supports")
    return PartGeometry(t, (), (piece,), dirs, {})
