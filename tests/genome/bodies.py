"""Small hand-built bodies shared by the genome tests."""

from __future__ import annotations

from genome.body import Body, Part
from genome.parts import PartType


def leaf(part_id: str, part_type: PartType = PartType.FIXED_BRICK, orientation: int = 0) -> Part:
    """A part with no children."""
    return Part(part_id, part_type, orientation)


def chain(part_id: str, part_type: PartType, slot: int, child: Part, orientation: int = 0) -> Part:
    """A part with one child at `slot`."""
    return Part(part_id, part_type, orientation, None, (), ((slot, child),))


def spider9() -> Body:
    """Core with one ActiveHinge + FixedBrick leg on each of its four faces (9 parts)."""
    legs = tuple(
        (s, chain(f"I{s}", PartType.ACTIVE_HINGE, 0, leaf(f"F{s}"), orientation=1 if s < 2 else 0))
        for s in range(4)
    )
    return Body(Part("E0", PartType.CORE, 0, None, (), legs))


def brick_ring() -> Body:
    """Bricks turning left at every step from the core's left face: F2 runs into the core."""
    tail = leaf("F3")
    for k in (2, 1, 0):
        tail = chain(f"F{k}", PartType.FIXED_BRICK, 1, tail)
    return Body(Part("E0", PartType.CORE, 0, None, (), ((0, tail),)))
