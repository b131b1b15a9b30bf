"""A robot's position fix on the arena floor: what tracking produces and the server stores."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Fix:
    """Where a marker was seen: floor metres, heading counter-clockwise from +x (rad), time (s)."""

    marker: int
    x: float
    y: float
    heading: float
    t: float
