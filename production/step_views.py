"""A picture per build step: the robot as built so far, seen from the front right and above,
with the part that step adds in colour and the rest in grey.

Rendered from the CAD meshes without a GPU: an orthographic view, flat shading, and each
part rasterised on its own (Pillow polygons in painter's order, far to near, into a buffer
of triangle numbers); the parts are then composed pixel by pixel by their depth, taken
from each visible triangle's plane, so a step costs one part's drawing and a few array
operations. Drawn at SUPERSAMPLE times the size and scaled down, for smooth edges.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from production.files import assembled_meshes
from production.plan import Plan

STEPS_FOLDER = "steps"
PICTURE_PX = (480, 340)
SUPERSAMPLE = 2
# Towards the camera (world: x right, y back, z up): from the front right, above.
VIEW_FROM = (0.55, -1.0, 0.75)
LIGHT_FROM = (0.2, -0.6, 1.0)
AMBIENT = 0.35
HIGHLIGHT_RGB = (232, 110, 24)
BUILT_RGB = (178, 182, 188)
EDGE_SHADE = 0.45  # silhouettes and part boundaries are drawn this much darker
EDGE_DEPTH_MM = 3.0  # a depth jump larger than this between neighbouring pixels is an edge
MARGIN_PX = 12


@dataclass(frozen=True)
class Camera:
    """An orthographic view: screen axes and depth direction (unit vectors), and the pixel
    mapping of the whole robot."""

    right: NDArray[np.float64]
    up: NDArray[np.float64]
    towards: NDArray[np.float64]
    scale: float  # pixels per mm
    offset: tuple[float, float]
    size: tuple[int, int]

    def pixels(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """(..., 3) world points (mm) to (..., 2) pixel coordinates."""
        x = self.offset[0] + self.scale * (points @ self.right)
        y = self.offset[1] - self.scale * (points @ self.up)
        return np.stack([x, y], axis=-1)


def _unit(v: tuple[float, float, float] | NDArray[np.float64]) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=np.float64)
    return np.asarray(a / np.linalg.norm(a))


def camera_for(points: NDArray[np.float64], size: tuple[int, int]) -> Camera:
    """The camera that fits every point (mm) into an image of `size` pixels."""
    towards = _unit(VIEW_FROM)
    right = _unit(np.cross(-towards, (0.0, 0.0, 1.0)))
    up = np.cross(right, -towards)
    sx, sy = points @ right, points @ up
    w, h = size
    margin = MARGIN_PX * SUPERSAMPLE
    scale = min(
        (w - 2 * margin) / max(float(np.ptp(sx)), 1e-9),
        (h - 2 * margin) / max(float(np.ptp(sy)), 1e-9),
    )
    offset = (
        w / 2 - scale * (float(sx.max()) + float(sx.min())) / 2,
        h / 2 + scale * (float(sy.max()) + float(sy.min())) / 2,
    )
    return Camera(right, up, towards, scale, offset, size)


@dataclass(frozen=True)
class PartImage:
    """One part drawn alone inside its bounding box (`rows`, `cols` of the picture): per pixel
    its depth towards the camera (-inf where empty) and its brightness."""

    rows: slice
    cols: slice
    depth: NDArray[np.float32]
    brightness: NDArray[np.float32]


def draw_part(triangles: NDArray[np.float64], camera: Camera) -> PartImage:
    """Rasterise one part's triangles (n x 3 x 3, mm)."""
    w, h = camera.size
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    facing = normals @ camera.towards > 1e-9 * np.linalg.norm(normals, axis=1)
    tri = triangles[facing]
    normals = normals[facing] / np.linalg.norm(normals[facing], axis=1, keepdims=True)
    px = camera.pixels(tri)  # n x 3 x 2
    x0 = max(int(np.floor(px[..., 0].min())) - 1, 0)
    y0 = max(int(np.floor(px[..., 1].min())) - 1, 0)
    x1 = min(int(np.ceil(px[..., 0].max())) + 2, w)
    y1 = min(int(np.ceil(px[..., 1].max())) + 2, h)
    px = px - (x0, y0)  # into the box
    depth = tri @ camera.towards  # n x 3
    order = np.argsort(depth.mean(axis=1))  # far first: nearer triangles paint over
    index = Image.new("I", (x1 - x0, y1 - y0), 0)
    draw = ImageDraw.Draw(index)
    for i in order:
        draw.polygon([tuple(p) for p in px[i]], fill=int(i) + 1)
    ids = np.asarray(index, dtype=np.int64) - 1
    # Depth at each pixel from its triangle's plane: d = a x + b y + c.
    e1, e2 = px[:, 1] - px[:, 0], px[:, 2] - px[:, 0]
    d1, d2 = depth[:, 1] - depth[:, 0], depth[:, 2] - depth[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    det = np.where(np.abs(det) < 1e-12, 1e-12, det)
    a = (d1 * e2[:, 1] - d2 * e1[:, 1]) / det
    b = (d2 * e1[:, 0] - d1 * e2[:, 0]) / det
    c = depth[:, 0] - a * px[:, 0, 0] - b * px[:, 0, 1]
    shade = AMBIENT + (1 - AMBIENT) * np.clip(normals @ _unit(LIGHT_FROM), 0.0, 1.0)
    ys, xs = np.nonzero(ids >= 0)
    k = ids[ys, xs]
    out_depth = np.full(ids.shape, -np.inf, dtype=np.float32)
    out_depth[ys, xs] = a[k] * (xs + 0.5) + b[k] * (ys + 0.5) + c[k]
    brightness = np.zeros(ids.shape, dtype=np.float32)
    brightness[ys, xs] = shade[k]
    return PartImage(slice(y0, y1), slice(x0, x1), out_depth, brightness)


def part_triangles(plan: Plan) -> dict[str, NDArray[np.float64]]:
    """Every part's triangles in the world at rest (mm), by part id."""
    by_part: dict[str, list[trimesh.Trimesh]] = {}
    for name, mesh in assembled_meshes(plan):
        by_part.setdefault(name.split(".", 1)[0], []).append(mesh)
    return {
        pid: np.concatenate([np.asarray(m.triangles) for m in meshes])
        for pid, meshes in by_part.items()
    }


def _edges(owner: NDArray[np.int32], depth: NDArray[np.float32]) -> NDArray[np.bool_]:
    """Pixels where the owning part changes or the depth jumps: outlines and creases."""
    edge = np.zeros(owner.shape, dtype=bool)
    finite = np.where(np.isfinite(depth), depth, np.float32(-1e9))
    for axis in (0, 1):
        jump = (np.diff(owner, axis=axis) != 0) | (
            np.abs(np.diff(finite, axis=axis)) > EDGE_DEPTH_MM
        )
        if axis == 0:
            edge[1:] |= jump
            edge[:-1] |= jump
        else:
            edge[:, 1:] |= jump
            edge[:, :-1] |= jump
    return edge & (owner >= 0)


class _Composer:
    """The picture built so far: depth, brightness, owning part (the step that added it, -1
    for none) and the shaded grey picture, each updated only where a new part lands."""

    def __init__(self, size: tuple[int, int]) -> None:
        w, h = size
        self.depth = np.full((h, w), -np.inf, dtype=np.float32)
        self.brightness = np.zeros((h, w), dtype=np.float32)
        self.owner = np.full((h, w), -1, dtype=np.int32)
        self.edge = np.zeros((h, w), dtype=bool)
        self.grey = np.full((h, w, 3), 255, dtype=np.uint8)

    def add(self, part: PartImage, number: int) -> tuple[slice, slice]:
        """Put a part in; returns the region (one pixel wider than its box) that changed."""
        box = (part.rows, part.cols)
        nearer = part.depth > self.depth[box]
        self.depth[box][nearer] = part.depth[nearer]
        self.brightness[box][nearer] = part.brightness[nearer]
        self.owner[box][nearer] = number
        h, w = self.owner.shape
        rows = slice(max(part.rows.start - 1, 0), min(part.rows.stop + 1, h))
        cols = slice(max(part.cols.start - 1, 0), min(part.cols.stop + 1, w))
        region = (rows, cols)
        self.edge[region] = _edges(self.owner[region], self.depth[region])
        self.grey[region] = self._shaded(region, np.array(BUILT_RGB, dtype=np.float32))
        return region

    def _shaded(self, region: tuple[slice, slice], rgb: NDArray[np.float32]) -> NDArray[np.uint8]:
        shaded = self.brightness[region][..., None] * rgb
        shaded[self.edge[region]] *= EDGE_SHADE
        shaded[self.owner[region] < 0] = 255.0
        return np.asarray(np.clip(shaded, 0, 255), dtype=np.uint8)

    def picture(self, number: int, region: tuple[slice, slice]) -> NDArray[np.uint8]:
        """The picture so far with part `number` (inside `region`) highlighted."""
        out = self.grey.copy()
        added = self.owner[region] == number
        out[region][added] = self._shaded(region, np.array(HIGHLIGHT_RGB, dtype=np.float32))[added]
        return out


def step_pictures(plan: Plan, size: tuple[int, int] = PICTURE_PX) -> list[Image.Image]:
    """One picture per build step (plan.steps order), the added part highlighted."""
    triangles = part_triangles(plan)
    order = [plan.body.root.id] + [c.child.id for c in plan.connections]
    big = (size[0] * SUPERSAMPLE, size[1] * SUPERSAMPLE)
    camera = camera_for(np.concatenate([t.reshape(-1, 3) for t in triangles.values()]), big)
    composer = _Composer(big)
    pictures = []
    for number, part_id in enumerate(order):
        region = composer.add(draw_part(triangles[part_id], camera), number)
        if number > 0:  # the core alone is no step
            image = Image.fromarray(composer.picture(number, region), "RGB")
            pictures.append(image.reduce(SUPERSAMPLE))
    return pictures


def step_picture_path(number: int) -> str:
    """Where step `number`'s picture lives in the pack."""
    return f"{STEPS_FOLDER}/step-{number:02d}.png"


def write_step_pictures(plan: Plan, out: Path, size: tuple[int, int] = PICTURE_PX) -> list[Path]:
    """The step pictures as PNGs in the pack's steps folder."""
    (out / STEPS_FOLDER).mkdir(parents=True, exist_ok=True)
    paths = []
    for step, image in zip(plan.steps, step_pictures(plan, size), strict=True):
        path = out / step_picture_path(step.number)
        image.save(path)
        paths.append(path)
    return paths
