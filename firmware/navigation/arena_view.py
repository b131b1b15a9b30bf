"""What a navigating robot asks the arena: where the mating area is, the floor, the others."""

from __future__ import annotations

from dataclasses import dataclass

Point = tuple[float, float]


@dataclass(frozen=True)
class ArenaView:
    """The mating area's centre and the floor's size (m, GET /api/arena), and where the other
    robots are now (GET /api/robots, fixes at most a minute old)."""

    target: Point
    floor: Point | None = None
    others: tuple[Point, ...] = ()
