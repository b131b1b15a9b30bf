"""The robot seen from above: each part's box outline (convex hull of its corners on the
floor plane), lowest first, with its id at its centre."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genome.colours import colour_rgb
from production.plan import UNCOLOURED, Plan


@dataclass(frozen=True)
class Outline:
    """One part from above: polygon (mm, world x right, y up the page), label, fill."""

    part_id: str
    polygon: tuple[tuple[float, float], ...]
    centre: tuple[float, float]
    height: float
    rgb: tuple[int, int, int]


def _hull(points: NDArray[np.float64]) -> list[tuple[float, float]]:
    """Convex hull of 2D points, counter-clockwise (monotone chain)."""
    pts = sorted({(round(float(x), 6), round(float(y), 6)) for x, y in points})
    if len(pts) < 3:
        return pts

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def top_view(plan: Plan) -> list[Outline]:
    """Outlines of every part, drawn lowest first so higher parts cover lower ones."""
    out = []
    for pose in plan.poses:
        corners = pose.corners() * 1000.0
        colour = plan.body.part(pose.part_id).colour or UNCOLOURED
        rgb = (220, 220, 220) if colour == UNCOLOURED else colour_rgb(colour)
        out.append(
            Outline(
                pose.part_id,
                tuple(_hull(corners[:, :2])),
                (float(pose.position[0] * 1000), float(pose.position[1] * 1000)),
                float(corners[:, 2].max()),
                rgb,
            )
        )
    return sorted(out, key=lambda o: o.height)


def extent(outlines: list[Outline]) -> tuple[float, float, float, float]:
    """(min x, min y, max x, max y) over all outlines, mm."""
    pts = np.array([p for o in outlines for p in o.polygon])
    return (
        float(pts[:, 0].min()),
        float(pts[:, 1].min()),
        float(pts[:, 0].max()),
        float(pts[:, 1].max()),
    )


def light(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
    """A paler fill of a colour, so labels stay readable."""
    return (
        int(rgb[0] + (255 - rgb[0]) * 0.6),
        int(rgb[1] + (255 - rgb[1]) * 0.6),
        int(rgb[2] + (255 - rgb[2]) * 0.6),
    )
