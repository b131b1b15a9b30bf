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


def _rotate_about(v: FloatArray, axis: FloatArray, quarter_turns: int) -> FloatArray:
    """Rotate v (perpendicular to the unit axis) by quarter_turns x 90 degrees."""
    k = quarter_turns % 4
    cos, sin = ((1, 0), (0, 1), (-1, 0), (0, -1))[k]
    return np.asarray(cos * v + sin * np.cross(axis, v))


def _grid_step(normal: FloatArray) -> tuple[int, int]:
    """The top-down grid step of a slot: the dominant horizontal direction, or none."""
    nx, ny = float(normal[0]), float(normal[1])
    if max(abs(nx), abs(ny)) < 0.5:
        return (0, 0)
    if abs(nx) >= abs(ny):
        return (1 if nx > 0 else -1, 0)
    return (0, 1 if ny > 0 else -1)


def poses(body: Body) -> list[PartPose]:
    """The rest pose of every part, depth-first from the core."""
    core = body.root
    out: list[PartPose] = [
        PartPose(core.id, core.type, np.zeros(3), np.eye(3), part_size(core.type), None, (0, 0))
    ]
    stack: list[tuple[Part, PartPose]] = [(c, out[0]) for _, c in reversed(core.children)]
    slots: list[int] = [s for s, _ in reversed(core.children)]
    while stack:
        part, parent_pose = stack.pop()
        slot = slots.pop()
        parent = body.part(parent_pose.part_id)
        frame = slot_frame(parent.type, slot, parent.params)
        r = parent_pose.rotation
        anchor = parent_pose.position + r @ np.array(frame.position)
        normal = r @ np.array(frame.normal)
        tangent = _rotate_about(r @ np.array(frame.tangent), normal, part.orientation)
        rotation = np.column_stack([normal, np.cross(tangent, normal), tangent])
        size = part_size(part.type, part.params)
        position = anchor + normal * (size[0] / 2)
        gx, gy = _grid_step(normal)
        grid = (parent_pose.grid[0] + gx, parent_pose.grid[1] + gy)
        pose = PartPose(part.id, part.type, position, rotation, size, parent_pose.part_id, grid)
        out.append(pose)
        for s, c in reversed(part.children):
            stack.append((c, pose))
            slots.append(s)
    return out


def bounding_box(body: Body) -> tuple[FloatArray, FloatArray]:
    """Axis-aligned bounding box (min corner, max corner) of the body at rest, metres."""
    corners = np.vstack([p.corners() for p in poses(body)])
    return corners.min(axis=0), corners.max(axis=0)


def _axis_aligned(rotation: FloatArray) -> bool:
    return bool(np.all(np.isclose(np.abs(rotation), np.round(np.abs(rotation)), atol=1e-9)))


def _obb_overlap(a: PartPose, b: PartPose, shrink: float) -> bool:
    """Separating-axis test of two boxes, each shrunk by `shrink` on every face."""
    ha = np.maximum(np.array(a.size) / 2 - shrink, 0.0)
    hb = np.maximum(np.array(b.size) / 2 - shrink, 0.0)
    ra, rb = a.rotation, b.rotation
    d = b.position - a.position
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
    ps = poses(body)
    n = len(ps)
    if n < 2:
        return []
    centres = np.array([p.position for p in ps])
    halves = np.array(
        [np.abs(p.rotation) @ np.maximum(np.array(p.size) / 2 - tolerance, 0) for p in ps]
    )
    lo, hi = centres - halves, centres + halves
    overlap = np.all((lo[:, None, :] < hi[None, :, :]) & (lo[None, :, :] < hi[:, None, :]), axis=2)
    ii, jj = np.nonzero(np.triu(overlap, k=1))
    aligned = [_axis_aligned(p.rotation) for p in ps]
    found: list[tuple[str, str]] = []
    for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
        a, b = ps[i], ps[j]
        if a.parent_id == b.part_id or b.parent_id == a.part_id:
            continue
        if (aligned[i] and aligned[j]) or _obb_overlap(a, b, tolerance):
            found.append((a.part_id, b.part_id))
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
