"""The parametric bar joint: a 10 mm plate of the bar's length whose far face is rotated
about the bar and tilted by the part's parameters.

Near the far end the bar is cut back to the child's face plane (inside the connector's
footprint), so a tilted child sits on the cut. Screws: clearance holes at the parent end with
windows for the heads; pilot holes along the far face's normal where they fit.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from genome.parts import PartType, default_params
from hardware.cad.connector import (
    Face,
    box_inside,
    face_holes,
    fitting_directions,
    parent_face,
    slot_face,
)
from hardware.cad.dims import (
    CLEARANCE,
    CONNECTOR_FACE,
    MIN_WALL,
    PLATE,
    SCREW_HEAD_D,
    SCREW_HEAD_H,
    box_mm,
)
from hardware.cad.model import FLAT, PartGeometry, Piece
from hardware.cad.solids import Solid, basis, box, placed, union

# Room for a screw head and a driver's tip, along the bar.
HEAD_WINDOW = SCREW_HEAD_H + 3.0


def _halfspace(normal: NDArray[np.float64], offset: float, reach: float) -> Solid:
    """The region {p : normal . p >= offset} within `reach` of the origin (a big box)."""
    frame = basis(normal)
    return placed(
        box((-reach, -reach, offset), (reach, reach, offset + 2 * reach)), frame, (0, 0, 0)
    )


def _far_end_cut(face: Face, size: tuple[float, float, float]) -> Solid:
    """What to remove at the far end: the child's side of the face plane, and a chamfer on
    every acute edge that plane makes with the bar (so no knife edge is thinner than
    MIN_WALL), both limited to the end where the child sits."""
    x = size[0]
    reach = 4 * max(size) + 2 * CONNECTOR_FACE
    n = np.asarray(face.normal)
    c = np.asarray(face.centre)
    regions = [_halfspace(n, float(n @ c), reach)]
    for axis in range(3):
        for sign in (-1.0, 1.0):
            f = np.zeros(3)
            f[axis] = sign
            cos = float(n @ f)  # acute edges only; parallel faces meet no edge
            if cos > -0.05 or cos < -0.999:
                continue
            m = (n + f) / np.linalg.norm(n + f)
            interior = math.pi - math.acos(max(-1.0, min(1.0, cos)))
            depth = MIN_WALL / math.sin(interior / 2)
            edge = (float(n @ c) + size[axis] / 2) / float(np.linalg.norm(n + f))
            regions.append(_halfspace(m, edge - depth, reach))
    end = box((x / 2 - CONNECTOR_FACE / 2, -reach, -reach), (x / 2 + reach, reach, reach))
    return union(r ^ end for r in regions)


def _pilot_depth(face: Face, size: tuple[float, float, float]) -> float:
    """Blind pilot depth at a face: PLATE, or less where the bar behind is thinner."""
    n = np.asarray(face.normal)
    c = np.asarray(face.centre)
    half = np.asarray(size) / 2
    # Distance from the face centre along -n to the box's boundary (slab exit).
    with np.errstate(divide="ignore"):
        exits = np.where(n > 1e-9, (c + half) / n, np.where(n < -1e-9, (c - half) / n, np.inf))
    available = float(np.min(exits))
    return min(PLATE, available - MIN_WALL)


def bar_name(params: tuple[float, ...]) -> str:
    """File stem of a bar: its length (mm), tilt and rotation (degrees), rounded."""
    length, tilt, rotation = params
    return (
        f"ParametricJoint-L{length * 1000:.0f}-T{np.degrees(tilt):.0f}-R{np.degrees(rotation):.0f}"
    )


def parametric_joint(params: tuple[float, ...] = ()) -> PartGeometry:
    """The bar for (length m, tilt rad, rotation rad); defaults from the catalogue."""
    t = PartType.PARAMETRIC_JOINT
    p = params or default_params(t)
    x, y, z = box_mm(t, p)
    if x < 2 * (PLATE + HEAD_WINDOW):
        raise ValueError(f"parametric joint: a {x:.0f} mm bar is too short to take its screws")
    far = slot_face(t, 0, p)
    solid = box((-x / 2, -y / 2, -z / 2), (x / 2, y / 2, z / 2)) - _far_end_cut(far, (x, y, z))
    in_box = box_inside((x, y, z))
    n = np.asarray(far.normal)
    centre = np.asarray(far.centre)

    def inside(points: NDArray[np.float64]) -> NDArray[np.bool_]:
        at_end = points[:, 0] >= x / 2 - CONNECTOR_FACE / 2
        in_front = ((points - centre) @ n > 1e-6) & at_end
        return np.asarray(in_box(points) & ~in_front)

    pf = parent_face(t, p)
    parent_dirs = fitting_directions(pf, inside)
    slot_dirs = fitting_directions(far, inside)
    cuts = [
        face_holes(pf, parent_dirs, pilot=False, cable=False, depth=PLATE + 1),
        face_holes(far, slot_dirs, pilot=True, cable=False, depth=_pilot_depth(far, (x, y, z))),
    ]
    half_w = SCREW_HEAD_D / 2 + CLEARANCE + 0.5
    for d in sorted(parent_dirs):
        c = pf.screw_centre(d)
        cuts.append(
            box(
                (-x / 2 + PLATE, c[1] - half_w, -z / 2 - 1),
                (-x / 2 + PLATE + HEAD_WINDOW, c[1] + half_w, z / 2 + 1),
            )
        )
    solid = solid - union(cuts)
    piece = Piece(bar_name(p), solid, FLAT, "flat, no supports")
    return PartGeometry(t, p, (piece,), parent_dirs, {0: slot_dirs})
