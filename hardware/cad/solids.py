"""Small constructors over manifold3d: boxes by corners, cylinders along any axis, frames."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import manifold3d
import numpy as np
from manifold3d import Manifold as Solid
from numpy.typing import NDArray

from hardware.cad.dims import CIRCLE_SEGMENTS

V3 = Sequence[float] | NDArray[np.float64]

__all__ = [
    "V3",
    "Solid",
    "basis",
    "box",
    "centred_box",
    "cylinder",
    "hull",
    "placed",
    "rotation_to",
    "union",
]


def box(lo: V3, hi: V3) -> Solid:
    """The axis-aligned box between two corners."""
    size = [float(h) - float(a) for a, h in zip(lo, hi, strict=True)]
    if min(size) <= 0:
        raise ValueError(f"empty box {tuple(lo)} .. {tuple(hi)}")
    return Solid.cube(size).translate([float(a) for a in lo])


def centred_box(centre: V3, size: V3) -> Solid:
    """The axis-aligned box of this size around a centre."""
    half = [float(s) / 2 for s in size]
    return box(
        [c - h for c, h in zip(centre, half, strict=True)],
        [c + h for c, h in zip(centre, half, strict=True)],
    )


def basis(direction: V3) -> NDArray[np.float64]:
    """A rotation whose third column is the unit vector along `direction`."""
    z = np.asarray(direction, dtype=float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def placed(solid: Solid, rotation: NDArray[np.float64], origin: V3) -> Solid:
    """`solid` turned by `rotation` (columns = new axes) and moved to `origin`."""
    m = np.column_stack([rotation, np.asarray(origin, dtype=float)])
    return solid.transform(m)


def cylinder(start: V3, direction: V3, length: float, diameter: float, segments: int = 0) -> Solid:
    """A cylinder from `start` along `direction` (any length vector) for `length`."""
    c = Solid.cylinder(length, diameter / 2, -1.0, segments or CIRCLE_SEGMENTS)
    return placed(c, basis(direction), start)


def union(solids: Iterable[Solid]) -> Solid:
    """Union of many solids in one batch."""
    items = list(solids)
    if not items:
        return Solid()
    return Solid.batch_boolean(items, manifold3d.OpType.Add)


def hull(solids: Iterable[Solid]) -> Solid:
    """Convex hull of several solids."""
    return Solid.batch_hull(list(solids))


def rotation_to(columns: Sequence[V3]) -> NDArray[np.float64]:
    """A rotation from its three columns (the images of x, y and z)."""
    return np.column_stack([np.asarray(c, dtype=float) for c in columns])
