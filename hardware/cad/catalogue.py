"""Geometry of any catalogue part: one entry point over the part modules."""

from __future__ import annotations

from genome.parts import PartType
from hardware.cad.bar import parametric_joint
from hardware.cad.brick import fixed_brick
from hardware.cad.core import core
from hardware.cad.dims import DEFAULT_PI
from hardware.cad.hinges import active_hinge, passive_hinge
from hardware.cad.model import PartGeometry
from hardware.cad.sensors import light_sensor, touch_sensor


def part_geometry(
    part_type: PartType, params: tuple[float, ...] = (), board: str = DEFAULT_PI
) -> PartGeometry:
    """The printed pieces of a part type (with its parameters; `board` for the core)."""
    if part_type is PartType.CORE:
        return core(board)
    if part_type is PartType.FIXED_BRICK:
        return fixed_brick()
    if part_type is PartType.ACTIVE_HINGE:
        return active_hinge()
    if part_type is PartType.PASSIVE_HINGE:
        return passive_hinge()
    if part_type is PartType.PARAMETRIC_JOINT:
        return parametric_joint(params)
    if part_type is PartType.TOUCH_SENSOR:
        return touch_sensor()
    return light_sensor()
