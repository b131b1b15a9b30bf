"""Bodies of the thesis test suite built by hand (the zoo loader may not be importable yet)."""

from __future__ import annotations

from genome.body import Body, Part
from genome.parts import PartType


def _leg(name: str, hinges: int) -> Part:
    """A leg: hinges, each followed by a brick (spider legs: orientations 1/3, then 0/0)."""
    tail: Part | None = None
    for k in reversed(range(hinges)):
        brick = Part(f"{name}{k}", PartType.FIXED_BRICK, 3 if k % 2 == 0 else 0)
        if tail is not None:
            brick = brick.with_child(0, tail)
        joint = Part(f"{name}{k}Joint", PartType.ACTIVE_HINGE, 1 if k % 2 == 0 else 0)
        tail = joint.with_child(0, brick)
    assert tail is not None
    return tail


def spider(hinges_per_leg: int = 2) -> Body:
    """spider9 (2 hinges per leg, as genome/zoo/spider9.txt) or spider13 (3)."""
    core = Part("Core", PartType.CORE)
    for slot, leg in ((0, "Leg3"), (1, "Leg2"), (2, "Leg0"), (3, "Leg1")):
        core = core.with_child(slot, _leg(leg, hinges_per_leg))
    return Body(core)
