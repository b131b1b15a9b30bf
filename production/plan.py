"""What to print, buy and do for one robot: printed items (identical pieces counted), the
connections with their screws, build steps in tree order and the wiring table.

Everything here is plain data computed from the genome and the CAD; the writers
(files.py, sheet_html.py, sheet_pdf.py) only format it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from genome.body import Body, Part
from genome.geometry import PartPose, poses
from genome.parts import PartType
from hardware.cad import PartGeometry, Piece, part_geometry
from hardware.cad.connector import common_screws

# Slot names of the catalogue (docs/parts.md), for the build steps.
SLOT_NAMES: dict[PartType, dict[int, str]] = {
    PartType.CORE: {0: "left (-x)", 1: "right (+x)", 2: "front (-y)", 3: "back (+y)"},
    PartType.FIXED_BRICK: {0: "far face", 1: "left side", 2: "right side"},
    PartType.ACTIVE_HINGE: {0: "far face"},
    PartType.PASSIVE_HINGE: {0: "far face"},
    PartType.PARAMETRIC_JOINT: {0: "far face"},
}
UNCOLOURED = "ANY"


@dataclass(frozen=True)
class PrintedItem:
    """One printed piece design in one colour, and the parts that use it."""

    piece: Piece
    colour: str
    part_ids: tuple[str, ...]

    @property
    def count(self) -> int:
        """How many to print."""
        return len(self.part_ids)


@dataclass(frozen=True)
class Connection:
    """A child fixed to its parent's slot, and the connector screws that join them."""

    parent_id: str
    slot: int
    child: Part
    screws: int


# A servo's own lead reaches the hat from a hinge fixed straight to the core; a hinge more
# than one segment out (segment: one connection of the body tree between the core and it)
# gets an extension lead, the shortest usual length that covers its whole cable route alone.
OWN_LEAD_SEGMENTS = 1
EXTENSION_LEADS_MM = (150, 300, 500, 1000, 2000)


@dataclass(frozen=True)
class WiringRow:
    """An active hinge, the servo-driver channel it is plugged into and its lead."""

    hinge_id: str
    channel: int
    segments: int  # connections of the body tree between the core and the hinge
    route_mm: float  # the cable's way back: through every part's centre to the core's
    extension_mm: int | None  # the extension lead it needs, None when its own lead reaches

    @property
    def lead_words(self) -> str:
        """The lead, in words for the wiring table."""
        if self.extension_mm is None:
            return "its own lead"
        return f"+ {self.extension_mm} mm extension lead"


def _wiring_row(hinge_id: str, channel: int, pose_of: dict[str, PartPose]) -> WiringRow:
    segments, route = 0, 0.0
    pose = pose_of[hinge_id]
    while pose.parent_id is not None:
        parent = pose_of[pose.parent_id]
        segments += 1
        route += float(np.linalg.norm(pose.position - parent.position)) * 1000.0
        pose = parent
    extension = None
    if segments > OWN_LEAD_SEGMENTS:
        extension = next((mm for mm in EXTENSION_LEADS_MM if mm >= route), EXTENSION_LEADS_MM[-1])
    return WiringRow(hinge_id, channel, segments, route, extension)


@dataclass(frozen=True)
class BuildStep:
    """One assembly step: fix a part to its parent (tree order)."""

    number: int
    text: str


@dataclass(frozen=True)
class Plan:
    """Everything the build pack is made from."""

    name: str
    body: Body
    poses: tuple[PartPose, ...]
    geometry: dict[str, PartGeometry]  # by part id
    items: tuple[PrintedItem, ...]
    connections: tuple[Connection, ...]
    wiring: tuple[WiringRow, ...]
    steps: tuple[BuildStep, ...]
    board: str
    marker_id: int


def colour_of(part: Part) -> str:
    """The filament colour of a part: its genome colour, or ANY when it has none."""
    return part.colour or UNCOLOURED


def _geometry_key(part: Part) -> tuple[PartType, tuple[float, ...]]:
    return (part.type, tuple(round(p, 6) for p in part.params))


def _connections(body: Body, geometry: dict[str, PartGeometry]) -> list[Connection]:
    out: list[Connection] = []
    for parent in body.parts():
        for slot, child in parent.children:
            g_parent, g_child = geometry[parent.id], geometry[child.id]
            screws = common_screws(
                g_child.parent_screws, child.orientation, g_parent.slot_screws[slot]
            )
            out.append(Connection(parent.id, slot, child, screws))
    return out


def _axis_words(pose: PartPose) -> str:
    """How a hinge's axis lies at rest, in words for the builder."""
    _, axis = pose.joint_axis()
    vertical = abs(float(axis[2])) > math.cos(math.radians(45))
    return (
        "axis vertical: the limb swings sideways" if vertical else "axis horizontal: the limb lifts"
    )


def _steps(connections: list[Connection], pose_of: dict[str, PartPose]) -> list[BuildStep]:
    steps: list[BuildStep] = []
    for c in connections:
        child = c.child
        parent_type = pose_of[c.parent_id].type
        slot_name = SLOT_NAMES.get(parent_type, {}).get(c.slot, f"slot {c.slot}")
        text = (
            f"Fix {child.id} ({child.type.value}) to {c.parent_id}'s slot {c.slot} "
            f"({slot_name}), orientation {child.orientation} "
            f"({child.orientation * 90} deg about the slot's normal)"
        )
        if child.type in (PartType.ACTIVE_HINGE, PartType.PASSIVE_HINGE):
            text += f"; {_axis_words(pose_of[child.id])}"
        if child.type is PartType.PARAMETRIC_JOINT:
            length, tilt, rotation = child.params
            text += (
                f"; bar {length * 1000:.0f} mm, tilt {math.degrees(tilt):.0f} deg, "
                f"rotation {math.degrees(rotation):.0f} deg"
            )
        text += (
            f" with {c.screws} M2 x 8 screws."
            if c.screws
            else ": no common screw holes (two bars crossed), glue it (CA glue)."
        )
        steps.append(BuildStep(len(steps) + 1, text))
    return steps


def make_plan(body: Body, name: str, marker_id: int, board: str, channels: list[int]) -> Plan:
    """The plan of a robot; `channels` are the servo channels in active-hinge order."""
    hinges = body.active_hinges()
    if len(channels) != len(hinges):
        raise ValueError(f"{name}: {len(hinges)} active hinges but {len(channels)} channels")
    cache: dict[tuple[PartType, tuple[float, ...]], PartGeometry] = {}
    geometry: dict[str, PartGeometry] = {}
    for part in body.parts():
        key = _geometry_key(part)
        if key not in cache:
            cache[key] = part_geometry(part.type, part.params, board)
        geometry[part.id] = cache[key]
    grouped: dict[tuple[str, str], tuple[Piece, list[str]]] = {}
    for part in body.parts():
        for piece in geometry[part.id].pieces:
            grouped.setdefault((piece.name, colour_of(part)), (piece, []))[1].append(part.id)
    items = tuple(
        PrintedItem(piece, colour, tuple(ids))
        for (_, colour), (piece, ids) in sorted(grouped.items(), key=lambda kv: kv[0][::-1])
    )
    all_poses = tuple(poses(body))
    pose_of = {p.part_id: p for p in all_poses}
    connections = _connections(body, geometry)
    wiring = tuple(_wiring_row(h.id, ch, pose_of) for h, ch in zip(hinges, channels, strict=True))
    return Plan(
        name,
        body,
        all_poses,
        geometry,
        items,
        tuple(connections),
        wiring,
        tuple(_steps(connections, pose_of)),
        board,
        marker_id,
    )


def world_transform(pose: PartPose) -> np.ndarray:
    """The 3 x 4 transform (mm) from a part's frame to the world at rest."""
    return np.column_stack([pose.rotation, pose.position * 1000.0])
