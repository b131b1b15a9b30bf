"""The robot seen from above, laid out once on paper for both the HTML and the PDF: each
part's box outline (lowest first), its label, the hinge axes with their servo channels and
an arrow to the front.

Everything is in millimetres on the printed page (origin at the drawing's top left, y down),
so the labels are LABEL_PT points tall on A4 whatever the robot's size: a label that does
not fit inside its part becomes the number of the build step that adds the part (#n).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genome.colours import colour_rgb
from genome.geometry import PartPose
from genome.parts import PartType
from production.plan import UNCOLOURED, Plan

PT_MM = 25.4 / 72
LABEL_PT = 8.0  # the labels on paper; 7 pt and more stays legible on a printed A4
LINE_MM = LABEL_PT * PT_MM * 1.2
# Average glyph width of a sans-serif face in ems (Helvetica's digits and lower case are
# 0.50-0.56 em): what a label's width is judged by.
GLYPH_EM = 0.6
DRAWING_MAX_MM = (180.0, 170.0)  # the drawing's room on an A4 page (15 mm margins)
MARGIN_MM = 4.0
ARROW_ROOM_MM = 16.0  # below the robot: the front arrow and its word
AXIS_OVERHANG_MM = 2.5  # a hinge axis line sticks out of its part this far on each side
VERTICAL_AXIS_RADIUS_MM = 1.8
# An axis whose horizontal part is shorter than this (cosine) is drawn standing vertical.
_HORIZONTAL_COS = 0.3
HINGES = (PartType.ACTIVE_HINGE, PartType.PASSIVE_HINGE)

Point = tuple[float, float]


@dataclass(frozen=True)
class Outline:
    """One part from above: its polygon on paper, fill colour and height (drawing order)."""

    part_id: str
    polygon: tuple[Point, ...]
    height: float
    rgb: tuple[int, int, int]


@dataclass(frozen=True)
class Label:
    """A part's label: its lines, centred on `at`, on a white patch so lines under it do not
    hide it; `anchor` is the point it labels (a leader line joins them when they differ)."""

    part_id: str
    lines: tuple[str, ...]
    at: Point
    anchor: Point

    def box(self, size_mm: float) -> tuple[float, float, float, float]:
        """The patch behind the label: left, top, width, height (mm)."""
        w = max(text_width_mm(line, size_mm) for line in self.lines) + 1.0
        h = len(self.lines) * size_mm * 1.2 + 0.4
        return (self.at[0] - w / 2, self.at[1] - h / 2, w, h)


@dataclass(frozen=True)
class HingeAxis:
    """A hinge's axis seen from above: a line across the part, or a circle where it stands
    vertical (then `ends` are both the centre)."""

    part_id: str
    active: bool
    ends: tuple[Point, Point]

    @property
    def vertical(self) -> bool:
        """Whether the axis stands (nearly) vertical."""
        return self.ends[0] == self.ends[1]


@dataclass(frozen=True)
class TopView:
    """The whole drawing on paper (mm)."""

    width_mm: float
    height_mm: float
    scale: float  # paper mm per robot mm
    outlines: tuple[Outline, ...]
    axes: tuple[HingeAxis, ...]
    labels: tuple[Label, ...]
    arrow: tuple[Point, Point]  # tail, head
    numbered: tuple[tuple[int, str], ...]  # (#n, part id) of labels shortened to their step

    @property
    def label_mm(self) -> float:
        """The labels' font size on paper (mm)."""
        return LABEL_PT * PT_MM

    def caption(self) -> str:
        """What the symbols mean, and which part each #n is."""
        text = (
            "Seen from above at rest; the arrow points to the robot's front (-y, the core's "
            "slot 2). Labels are part ids; 'ch n' is an active hinge's servo channel. "
            "Red dashes: an active hinge's axis (the limb turns about it); grey dashes: a "
            "passive hinge's; a circle: an axis standing vertical (the limb swings sideways)."
        )
        if self.numbered:
            key = ", ".join(f"#{n} {part_id}" for n, part_id in self.numbered)
            text += f" Parts too small for their id show the build step that adds them: {key}."
        return text


def text_width_mm(text: str, size_mm: float) -> float:
    """A label's width on paper, judged by GLYPH_EM."""
    return len(text) * GLYPH_EM * size_mm


def _hull(points: NDArray[np.float64]) -> list[Point]:
    """Convex hull of 2D points, counter-clockwise (monotone chain)."""
    pts = sorted({(round(float(x), 6), round(float(y), 6)) for x, y in points})
    if len(pts) < 3:
        return pts

    def cross(o: Point, a: Point, b: Point) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[Point] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[Point] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _fill(plan: Plan, part_id: str) -> tuple[int, int, int]:
    colour = plan.body.part(part_id).colour or UNCOLOURED
    return (220, 220, 220) if colour == UNCOLOURED else colour_rgb(colour)


def top_view(plan: Plan) -> TopView:
    """The drawing of a plan, scaled to fit DRAWING_MAX_MM."""
    corners = {p.part_id: p.corners() * 1000.0 for p in plan.poses}
    every = np.vstack(list(corners.values()))
    x0, y0 = every[:, 0].min(), every[:, 1].min()
    x1, y1 = every[:, 0].max(), every[:, 1].max()
    room_w = DRAWING_MAX_MM[0] - 2 * MARGIN_MM
    room_h = DRAWING_MAX_MM[1] - 2 * MARGIN_MM - ARROW_ROOM_MM
    scale = min(room_w / max(x1 - x0, 1e-9), room_h / max(y1 - y0, 1e-9))

    def page(x: float, y: float) -> Point:
        return (MARGIN_MM + (x - x0) * scale, MARGIN_MM + (y1 - y) * scale)

    outlines = sorted(
        (
            Outline(
                pid,
                tuple(page(x, y) for x, y in _hull(c[:, :2])),
                float(c[:, 2].max()),
                _fill(plan, pid),
            )
            for pid, c in corners.items()
        ),
        key=lambda o: o.height,
    )
    channel = {w.hinge_id: w.channel for w in plan.wiring}
    step_of = {c.child.id: n for n, c in enumerate(plan.connections, 1)}
    size = LABEL_PT * PT_MM
    labels: list[Label] = []
    axes: list[HingeAxis] = []
    numbered: list[tuple[int, str]] = []
    for pose in plan.poses:
        pid = pose.part_id
        extra = (f"ch {channel[pid]}",) if pid in channel else ()
        at_mm = _label_point(pose) * 1000.0
        at = page(float(at_mm[0]), float(at_mm[1]))
        label = Label(pid, (pid, *extra), at, at)
        polygon = next(o for o in outlines if o.part_id == pid).polygon
        if not _inside(label.box(size), polygon) and pid in step_of:
            label = Label(pid, (f"#{step_of[pid]}", *extra), at, at)
            numbered.append((step_of[pid], pid))
        labels.append(_clear_of(label, labels, size))
        if pose.type in HINGES:
            axes.append(_axis(pose, page, scale))
    w_mm = 2 * MARGIN_MM + (x1 - x0) * scale
    h_mm = 2 * MARGIN_MM + (y1 - y0) * scale + ARROW_ROOM_MM
    core = plan.poses[0]
    ax = page(float(core.position[0] * 1000), y0)[0]
    tail_y = h_mm - ARROW_ROOM_MM - MARGIN_MM + 2.0
    head_y = h_mm - MARGIN_MM - LINE_MM
    return TopView(
        w_mm,
        h_mm,
        scale,
        tuple(outlines),
        tuple(axes),
        tuple(labels),
        ((ax, tail_y), (ax, head_y)),
        tuple(numbered),
    )


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return not (
        a[0] + a[2] <= b[0] or b[0] + b[2] <= a[0] or a[1] + a[3] <= b[1] or b[1] + b[3] <= a[1]
    )


def _clear_of(label: Label, placed: list[Label], size: float) -> Label:
    """The label moved up or down, nearest first, until it covers no label placed before
    (parts stacked in the view, such as a limb hanging below a brick, share a spot)."""
    boxes = [p.box(size) for p in placed]
    step = label.box(size)[3] + 0.3
    for k in range(40):
        dy = (k + 1) // 2 * step * (1 if k % 2 else -1)
        moved = Label(label.part_id, label.lines, (label.at[0], label.at[1] + dy), label.anchor)
        if not any(_overlap(moved.box(size), box) for box in boxes):
            return moved
    return label


def _inside(box: tuple[float, float, float, float], polygon: tuple[Point, ...]) -> bool:
    """Whether a label's patch lies within the bounding box of its part's outline."""
    xs, ys = [x for x, _ in polygon], [y for _, y in polygon]
    left, top, w, h = box
    return min(xs) <= left and left + w <= max(xs) and min(ys) <= top and top + h <= max(ys)


def _label_point(pose: PartPose) -> NDArray[np.float64]:
    """Where a part's label goes (m): its centre; for a hinge, halfway between the face it is
    fixed by and its axis, clear of the axis symbol."""
    if pose.type not in HINGES:
        return pose.position
    point, _ = pose.joint_axis()
    parent_face = pose.position - pose.rotation[:, 0] * pose.size[0] / 2
    return np.asarray((parent_face + point) / 2)


def _axis(pose: PartPose, page: Callable[[float, float], Point], scale: float) -> HingeAxis:
    """A hinge's axis across its part, sticking out AXIS_OVERHANG_MM on paper each side."""
    point, axis = pose.joint_axis()
    point_mm = point * 1000.0
    active = pose.type is PartType.ACTIVE_HINGE
    if math.hypot(float(axis[0]), float(axis[1])) < _HORIZONTAL_COS:
        centre = page(float(point_mm[0]), float(point_mm[1]))
        return HingeAxis(pose.part_id, active, (centre, centre))
    half = pose.size[1] * 1000.0 / 2 + AXIS_OVERHANG_MM / scale
    a = point_mm - axis * half
    b = point_mm + axis * half
    return HingeAxis(
        pose.part_id, active, (page(float(a[0]), float(a[1])), page(float(b[0]), float(b[1])))
    )


def light(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
    """A paler fill of a colour, so labels stay readable."""
    return (
        int(rgb[0] + (255 - rgb[0]) * 0.6),
        int(rgb[1] + (255 - rgb[1]) * 0.6),
        int(rgb[2] + (255 - rgb[2]) * 0.6),
    )


def arrow_head(tail: Point, head: Point, length_mm: float = 3.0) -> tuple[Point, Point, Point]:
    """The triangle of an arrow's head at `head`."""
    dx, dy = head[0] - tail[0], head[1] - tail[1]
    n = math.hypot(dx, dy) or 1.0
    ux, uy = dx / n, dy / n
    base = (head[0] - ux * length_mm, head[1] - uy * length_mm)
    half = length_mm * 0.45
    return (
        head,
        (base[0] - uy * half, base[1] + ux * half),
        (base[0] + uy * half, base[1] - ux * half),
    )
