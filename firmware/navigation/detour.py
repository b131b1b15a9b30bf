"""Around a robot that stands in the way: aim at a point beside it instead of at the target.

A fertile robot stands still at the edge of the mating area, on the straight way of a robot
coming after it. When another robot (the arena's positions) is closer than `clearance` to the
straight line from here to the target, the aim becomes a waypoint beside it, on the side that
makes the shorter way round (the tangent idea of the Bug family of planners, one obstacle at
a time); with the way clear the aim is the target again.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from firmware.navigation.arena_view import Point

WAYPOINT_FACTOR = 1.5  # a waypoint this many clearances to the side of the robot in the way


def _along(start: Point, end: Point, p: Point) -> tuple[float, float]:
    """(fraction along the segment of p's nearest point, distance of p from the segment)."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return 0.0, math.dist(start, p)
    u = ((p[0] - start[0]) * dx + (p[1] - start[1]) * dy) / length2
    u = min(max(u, 0.0), 1.0)
    return u, math.dist((start[0] + u * dx, start[1] + u * dy), p)


def aim(
    start: Point,
    target: Point,
    others: Iterable[Point],
    clearance: float,
    floor: Point | None = None,
) -> Point:
    """Where to head from `start` for `target` with robots at `others` on a floor of size
    `floor` (m; a waypoint closer than `clearance` to its walls is not taken)."""
    blocking = [
        (u, other)
        for other in others
        for u, gap in [_along(start, target, other)]
        if gap < clearance and 0.0 < u < 1.0 and math.dist(other, target) > clearance
    ]
    if not blocking:
        return target
    _, other = min(blocking)  # the first one on the way
    dx, dy = target[0] - start[0], target[1] - start[1]
    norm = math.hypot(dx, dy)
    left = (-dy / norm, dx / norm)
    side = WAYPOINT_FACTOR * clearance
    candidates = [
        (other[0] + sign * side * left[0], other[1] + sign * side * left[1]) for sign in (1, -1)
    ]
    if floor is not None:
        margin = 0.5 * clearance
        inside = [
            w
            for w in candidates
            if margin <= w[0] <= floor[0] - margin and margin <= w[1] <= floor[1] - margin
        ]
        candidates = inside or candidates
    return min(candidates, key=lambda w: math.dist(start, w) + math.dist(w, target))
