"""The one connector: four M2 screws in a "+" on a joining face, and a cable hole at its centre.

Directions of the "+" are numbered 0 = +u, 1 = +v, 2 = -u, 3 = -v in the face's own axes
(v = the slot's tangent, u = tangent x normal; on a part's parent face u = local +y and
v = local +z). A child attached with orientation k turns its directions by k quarter turns,
so its direction d lands on the parent's (d + k) mod 4. A face carries a screw in a direction
only where the hole and MIN_WALL around it fit in the part (a 10 mm bar has room for two).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genome.parts import PartType, slot_frame
from hardware.cad.dims import (
    CABLE_HOLE_D,
    MIN_WALL,
    MM_PER_M,
    PLATE,
    SCREW_CLEARANCE_D,
    SCREW_PILOT_D,
    SCREW_PITCH_RADIUS,
    box_mm,
)
from hardware.cad.solids import Solid, cylinder, union

Vec3 = tuple[float, float, float]
Inside = Callable[[NDArray[np.float64]], NDArray[np.bool_]]
ALL_DIRECTIONS = frozenset({0, 1, 2, 3})


@dataclass(frozen=True)
class Face:
    """A joining face in a part's frame (mm): centre, outward normal, in-face axes u, v."""

    centre: Vec3
    normal: Vec3
    u: Vec3
    v: Vec3

    def direction(self, d: int) -> NDArray[np.float64]:
        """Unit vector of "+" direction d (0 +u, 1 +v, 2 -u, 3 -v)."""
        sign = 1.0 if d < 2 else -1.0
        return sign * np.asarray(self.u if d % 2 == 0 else self.v)

    def screw_centre(self, d: int) -> NDArray[np.float64]:
        """Centre of the screw hole in direction d, on the face."""
        return np.asarray(self.centre) + SCREW_PITCH_RADIUS * self.direction(d)


def parent_face(part_type: PartType, params: tuple[float, ...] = ()) -> Face:
    """The face that touches the parent (local -x)."""
    x, _, _ = box_mm(part_type, params)
    return Face((-x / 2, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def slot_face(part_type: PartType, slot: int, params: tuple[float, ...] = ()) -> Face:
    """The face of a child slot, from the catalogue's slot frame."""
    frame = slot_frame(part_type, slot, params)
    n = np.asarray(frame.normal)
    t = np.asarray(frame.tangent)
    u = np.cross(t, n)
    centre = tuple(float(c) * MM_PER_M for c in frame.position)
    return Face(
        (centre[0], centre[1], centre[2]),
        (float(n[0]), float(n[1]), float(n[2])),
        (float(u[0]), float(u[1]), float(u[2])),
        (float(t[0]), float(t[1]), float(t[2])),
    )


def box_inside(size: Vec3, margin: float = 1e-6) -> Inside:
    """Point test for a part's catalogue box centred at the origin."""
    half = np.asarray(size) / 2 + margin

    def inside(points: NDArray[np.float64]) -> NDArray[np.bool_]:
        return np.asarray(np.all(np.abs(points) <= half, axis=1))

    return inside


def _ring(face: Face, centre: NDArray[np.float64], radius: float) -> NDArray[np.float64]:
    """Points of a circle in the face plane, at the face and one plate deep."""
    angles = np.linspace(0.0, 2 * math.pi, 24, endpoint=False)
    u, v, n = np.asarray(face.u), np.asarray(face.v), np.asarray(face.normal)
    circle = centre + radius * (np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v)
    depths = np.array([0.2, PLATE - 0.2])
    return np.vstack([circle - d * n for d in depths])


def fitting_directions(face: Face, inside: Inside) -> frozenset[int]:
    """The "+" directions whose screw hole, with MIN_WALL around it, fits in the part."""
    radius = SCREW_CLEARANCE_D / 2 + MIN_WALL
    return frozenset(
        d for d in range(4) if bool(np.all(inside(_ring(face, face.screw_centre(d), radius))))
    )


def cable_hole_fits(face: Face, inside: Inside) -> bool:
    """Whether the cable hole, with MIN_WALL around it, fits the face."""
    radius = CABLE_HOLE_D / 2 + MIN_WALL
    return bool(np.all(inside(_ring(face, np.asarray(face.centre), radius))))


def face_holes(
    face: Face, directions: frozenset[int], pilot: bool, cable: bool, depth: float = PLATE
) -> Solid:
    """The holes to cut into a face: pilot (parent side) or clearance (child side) holes."""
    n = np.asarray(face.normal)
    diameter = SCREW_PILOT_D if pilot else SCREW_CLEARANCE_D
    cuts = [
        cylinder(face.screw_centre(d) + 0.5 * n, -n, depth + 0.5, diameter)
        for d in sorted(directions)
    ]
    if cable:
        cuts.append(cylinder(np.asarray(face.centre) + 0.5 * n, -n, depth + 0.5, CABLE_HOLE_D))
    return union(cuts)


def turned(directions: frozenset[int], orientation: int) -> frozenset[int]:
    """A child's directions in its parent slot's terms, for an orientation (quarter turns)."""
    return frozenset((d + orientation) % 4 for d in directions)


def common_screws(child: frozenset[int], orientation: int, parent: frozenset[int]) -> int:
    """Screws that join a child's parent face to its parent's slot face."""
    return len(turned(child, orientation) & parent)
