"""Where every part sits: 3D poses at rest, the bounding box, self-intersection, and the
top-down grid coordinates of the hinges (the CPPN substrate).

The core's centre is the origin; world +z is up; all joints are at 0 (the rest pose).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genome.body import Body, Part
from genome.parts import PartType, part_size, slot_frame, spec

# Boxes closer than this are touching, not intersecting (printing tolerance, 1 mm).
CONTACT_TOLERANCE_M = 0.001

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PartPose:
    """A part's collision box in the world: centre, rotation (columns = local axes), size."""

    part_id: str
    type: PartType
    position: FloatArray
    rotation: FloatArray
    size: tuple[float, float, float]
    parent_id: str | None
    grid: tuple[int, int]

    def corners(self) -> FloatArray:
        """The box's eight corners in world coordinates (8 x 3)."""
        half = np.array(self.size) / 2
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return np.asarray(self.position + (signs * half) @ self.rotation.T)

    def joint_axis(self) -> tuple[FloatArray, FloatArray]:
        """A hinge's axis in the world: a point on it and its unit direction (local +y)."""
        offset = spec(self.type).axis_offset - self.size[0] / 2
        point = self.position + self.rotation[:, 0] * offset
        return point, self.rotation[:, 1].copy()


V3 = tuple[float, float, float]


def _cross(a: V3, b: V3) -> V3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _apply(r: tuple[V3, V3, V3], v: V3) -> V3:
    """Rotation (given by its columns) applied to v."""
    c0, c1, c2 = r
    return (
        c0[0] * v[0] + c1[0] * v[1] + c2[0] * v[2],
        c0[1] * v[0] + c1[1] * v[1] + c2[1] * v[2],
        c0[2] * v[0] + c1[2] * v[1] + c2[2] * v[2],
    )


def _rotate_about(v: V3, axis: V3, quarter_turns: int) -> V3:
    """Rotate v (perpendicular to the unit axis) by quarter_turns x 90 degrees."""
    k = quarter_turns % 4
    if k == 0:
        return v
    if k == 2:
        return (-v[0], -v[1], -v[2])
    w = _cross(axis, v)
    return w if k == 1 else (-w[0], -w[1], -w[2])


def _grid_step(normal: V3) -> tuple[int, int]:
    """The top-down grid step of a slot: the dominant horizontal direction, or none."""
    nx, ny = normal[0], normal[1]
    if max(abs(nx), abs(ny)) < 0.5:
        return (0, 0)
    if abs(nx) >= abs(ny):
        return (1 if nx > 0 else -1, 0)
    return (0, 1 if ny > 0 else -1)


@dataclass(frozen=True)
class _Frame:
    """Rest frame of one part in plain floats (fast path for validation)."""

    part: Part
    position: V3
    rotation: tuple[V3, V3, V3]
    size: V3
    parent: int
    grid: tuple[int, int]


def _frames(body: Body) -> list[_Frame]:
    core = body.root
    identity: tuple[V3, V3, V3] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    out = [_Frame(core, (0.0, 0.0, 0.0), identity, part_size(core.type), -1, (0, 0))]
    stack: list[tuple[int, int, Part]] = [(0, s, c) for s, c in reversed(core.children)]
    while stack:
        parent_index, slot, part = stack.pop()
        pf = out[parent_index]
        frame = slot_frame(pf.part.type, slot, pf.part.params)
        p = _apply(pf.rotation, frame.position)
        normal = _apply(pf.rotation, frame.normal)
        tangent = _rotate_about(_apply(pf.rotation, frame.tangent), normal, part.orientation)
        size = part_size(part.type, part.params)
        h = size[0] / 2
        position = (
            pf.position[0] + p[0] + normal[0] * h,
            pf.position[1] + p[1] + normal[1] * h,
            pf.position[2] + p[2] + normal[2] * h,
        )
        gx, gy = _grid_step(normal)
        grid = (pf.grid[0] + gx, pf.grid[1] + gy)
        rotation = (normal, _cross(tangent, normal), tangent)
        out.append(_Frame(part, position, rotation, size, parent_index, grid))
        index = len(out) - 1
        stack.extend((index, s, c) for s, c in reversed(part.children))
    return out


def poses(body: Body) -> list[PartPose]:
    """The rest pose of every part, depth-first from the core."""
    frames = _frames(body)
    return [
        PartPose(
            f.part.id,
            f.part.type,
            np.array(f.position),
            np.array(f.rotation).T,
            f.size,
            frames[f.parent].part.id if f.parent >= 0 else None,
            f.grid,
        )
        for f in frames
    ]


def bounding_box(body: Body) -> tuple[FloatArray, FloatArray]:
    """Axis-aligned bounding box (min corner, max corner) of the body at rest, metres."""
    corners = np.vstack([p.corners() for p in poses(body)])
    return corners.min(axis=0), corners.max(axis=0)


def _axis_aligned(rotation: tuple[V3, V3, V3]) -> bool:
    return all(abs(c) < 1e-9 or abs(abs(c) - 1.0) < 1e-9 for col in rotation for c in col)


def _obb_overlap(a: _Frame, b: _Frame, shrink: float) -> bool:
    """Separating-axis test of two boxes, each shrunk by `shrink` on every face."""
    ha = np.maximum(np.array(a.size) / 2 - shrink, 0.0)
    hb = np.maximum(np.array(b.size) / 2 - shrink, 0.0)
    ra, rb = np.array(a.rotation).T, np.array(b.rotation).T
    d = np.array(b.position) - np.array(a.position)
    axes = [ra[:, i] for i in range(3)] + [rb[:, i] for i in range(3)]
    axes += [np.cross(ra[:, i], rb[:, j]) for i in range(3) for j in range(3)]
    for axis in axes:
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            continue
        u = axis / norm
        pa = float(np.sum(ha * np.abs(ra.T @ u)))
        pb = float(np.sum(hb * np.abs(rb.T @ u)))
        if abs(float(d @ u)) >= pa + pb:
            return False
    return True


def intersections(body: Body, tolerance: float = CONTACT_TOLERANCE_M) -> list[tuple[str, str]]:
    """Pairs of part ids whose boxes overlap at rest (parent and child may touch)."""
    fs = _frames(body)
    if len(fs) < 2:
        return []
    centres = np.array([f.position for f in fs])
    rotations = np.abs(np.array([f.rotation for f in fs]))  # n x column x row
    halves = np.maximum(np.array([f.size for f in fs]) / 2 - tolerance, 0.0)
    extents = np.einsum("ncr,nc->nr", rotations, halves)
    lo, hi = centres - extents, centres + extents
    overlap = np.all((lo[:, None, :] < hi[None, :, :]) & (lo[None, :, :] < hi[:, None, :]), axis=2)
    ii, jj = np.nonzero(np.triu(overlap, k=1))
    found: list[tuple[str, str]] = []
    for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
        a, b = fs[i], fs[j]
        if a.parent == j or b.parent == i:
            continue
        aligned = _axis_aligned(a.rotation) and _axis_aligned(b.rotation)
        if aligned or _obb_overlap(a, b, tolerance):
            found.append((a.part.id, b.part.id))
    return found


def hinge_coordinates(body: Body) -> dict[str, tuple[int, int]]:
    """Top-down grid coordinate of every active hinge, core at (0, 0), one cell per part.

    This is the CPPN substrate of thesis §10.2.2: +x is the core's right (slot 1) and +y
    its back (slot 3).
    """
    return {p.part_id: p.grid for p in poses(body) if p.type is PartType.ACTIVE_HINGE}


def hinge_positions(body: Body) -> dict[str, tuple[float, float]]:
    """Top-down metric position (m) of every active hinge's axis, core centre at (0, 0)."""
    out: dict[str, tuple[float, float]] = {}
    for p in poses(body):
        if p.type is PartType.ACTIVE_HINGE:
            point, _ = p.joint_axis()
            out[p.part_id] = (float(point[0]), float(point[1]))
    return out
