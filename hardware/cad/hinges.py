"""Hinges: the active hinge (servo frame + horn-side bracket) and the passive hinge (two
leaves on an M3 pin). Both turn about local +y through the catalogue's axis offset.

Active hinge, in its frame (x from the parent face to the far face, axis along y): the
MG90S lies with its shaft on the axis and pointing +y, its case towards the parent; its
tabs rest on the cradle top and are screwed there. The bracket's arm is screwed to the horn
and carries the far connector plate, which stays outside the cradle's swept circle.
"""

from __future__ import annotations

import math

from genome.parts import PartType
from hardware.cad.connector import (
    box_inside,
    cable_hole_fits,
    face_holes,
    fitting_directions,
    parent_face,
    slot_face,
)
from hardware.cad.dims import (
    BRACKET_ARM,
    CABLE_CHAMBER_LEN,
    CABLE_CHANNEL_W,
    CLEARANCE,
    CRADLE_WALL,
    HINGE_PIN_CLEARANCE_D,
    HINGE_PIN_COUNTERBORE,
    HINGE_PIN_HEAD_D,
    HINGE_PIN_NUT_D,
    HORN_HOLE_RADIUS,
    HORN_RECESS_DEPTH,
    HORN_SCREW_CLEARANCE_D,
    HORN_SCREW_PILOT_D,
    KNUCKLE_GAP,
    MIN_WALL,
    PLATE,
    SCREW_CLEARANCE_D,
    SCREW_HEAD_D,
    SCREW_PITCH_RADIUS,
    SERVO_HEIGHT,
    SERVO_HORN_HUB_D,
    SERVO_LENGTH,
    SERVO_SHAFT_HEIGHT,
    SERVO_SHAFT_INSET,
    SERVO_TAB_BOTTOM,
    SERVO_TAB_HOLE_INSET,
    SERVO_TAB_SCREW_DEPTH,
    SERVO_TAB_SCREW_PILOT_D,
    SERVO_TAB_SPAN,
    SERVO_WIDTH,
    WALL,
    axis_offset_mm,
    box_mm,
)
from hardware.cad.model import FAR_FACE_DOWN, PARENT_FACE_DOWN, PartGeometry, Piece
from hardware.cad.solids import Solid, box, cylinder, hull, union

# Half width (z) of the servo cradle: the screw heads' tunnels beside the servo, walled.
HEAD_HALF = SCREW_HEAD_D / 2 + CLEARANCE
CRADLE_HALF_Z = SCREW_PITCH_RADIUS + HEAD_HALF + CRADLE_WALL


def _connector(
    solid: Solid, part_type: PartType, with_parent: bool, with_slot: bool
) -> tuple[Solid, frozenset[int], dict[int, frozenset[int]]]:
    """Cut the parent-face and/or far-face connector holes into a hinge piece."""
    x, y, z = box_mm(part_type)
    inside = box_inside((x, y, z))
    pf = parent_face(part_type)
    parent_dirs = fitting_directions(pf, inside)
    sf = slot_face(part_type, 0)
    slot_dirs = fitting_directions(sf, inside)
    if with_parent:
        solid = solid - face_holes(pf, parent_dirs, pilot=False, cable=cable_hole_fits(pf, inside))
    if with_slot:
        solid = solid - face_holes(sf, slot_dirs, pilot=True, cable=cable_hole_fits(sf, inside))
    return solid, parent_dirs, {0: slot_dirs}


def _servo_frame(axis_x: float, case_top: float) -> Solid:
    """The parent-side frame: connector plate and the cradle the servo drops into."""
    t = PartType.ACTIVE_HINGE
    x, y, z = box_mm(t)
    plate_in = -x / 2 + PLATE
    case_hi = axis_x + SERVO_SHAFT_INSET
    case_lo = case_hi - SERVO_LENGTH
    case_bottom = case_top - SERVO_HEIGHT
    tab_y = case_bottom + SERVO_TAB_BOTTOM
    tab_ext = (SERVO_TAB_SPAN - SERVO_LENGTH) / 2
    cradle_hi = case_hi + tab_ext + CRADLE_WALL
    plate = box((-x / 2, -y / 2, -z / 2), (plate_in, y / 2, z / 2))
    cradle = box((plate_in - 0.1, -y / 2, -CRADLE_HALF_Z), (cradle_hi, tab_y, CRADLE_HALF_Z))
    w = SERVO_WIDTH / 2 + CLEARANCE
    cuts = [
        # The pocket, open underneath: the servo hangs on its tabs.
        box((case_lo - CLEARANCE, -y / 2 - 1, -w), (case_hi + CLEARANCE, tab_y + 1, w)),
    ]
    for hx in (case_lo - tab_ext + SERVO_TAB_HOLE_INSET, case_hi + tab_ext - SERVO_TAB_HOLE_INSET):
        cuts.append(
            cylinder(
                (hx, tab_y + 0.5, 0),
                (0, -1, 0),
                SERVO_TAB_SCREW_DEPTH + 0.5,
                SERVO_TAB_SCREW_PILOT_D,
            )
        )
    # Tunnels for the connector screws' heads beside the servo (reached through the empty
    # pocket before the servo goes in), opened to the cradle top where they come close.
    for sz in (-1.0, 1.0):
        zc = sz * SCREW_PITCH_RADIUS
        cuts.append(
            box((plate_in, -HEAD_HALF, zc - HEAD_HALF), (case_lo + 0.5, tab_y + 1, zc + HEAD_HALF))
        )
    # The servo cable: out of the pocket's parent end, through a channel under the tab screw,
    # into a chamber behind the connector's cable hole (open at the cradle top).
    channel_top = tab_y - SERVO_TAB_SCREW_DEPTH - 1.5 * MIN_WALL
    bottom = case_bottom + WALL
    half_w = CABLE_CHANNEL_W / 2
    cuts.append(box((plate_in, bottom, -half_w), (case_lo + 0.5, channel_top, half_w)))
    chamber_half = SCREW_PITCH_RADIUS - HEAD_HALF - MIN_WALL - 0.15
    cuts.append(
        box(
            (plate_in, bottom, -chamber_half),
            (plate_in + CABLE_CHAMBER_LEN, tab_y + 1, chamber_half),
        )
    )
    frame = union([plate, cradle]) - union(cuts)
    # The bracket's plate must clear the cradle over the whole swing.
    reach = math.hypot(cradle_hi - axis_x, CRADLE_HALF_Z)
    if reach > x / 2 - PLATE - axis_x - CLEARANCE:
        raise ValueError(f"active hinge: the cradle ({reach:.1f} mm) reaches the bracket's swing")
    if channel_top - bottom < CABLE_CHANNEL_W:
        raise ValueError("active hinge: no room for the servo cable channel")
    return frame


def _bracket(axis_x: float) -> Solid:
    """The child-side bracket: the arm on the horn and the far connector plate."""
    x, y, z = box_mm(PartType.ACTIVE_HINGE)
    plate_in = x / 2 - PLATE
    arm_in = y / 2 - BRACKET_ARM
    plate = box((plate_in, -y / 2, -z / 2), (x / 2, y / 2, z / 2))
    hub_r = HORN_HOLE_RADIUS + HORN_SCREW_PILOT_D / 2 + WALL
    hub = cylinder((axis_x, arm_in, 0), (0, 1, 0), BRACKET_ARM, 2 * hub_r)
    root = box((plate_in - 1, arm_in, -z / 2), (plate_in, y / 2, z / 2))
    arm = hull([hub, root])
    cuts = [
        cylinder(
            (axis_x, arm_in - 0.5, 0),
            (0, 1, 0),
            HORN_RECESS_DEPTH + 0.5,
            SERVO_HORN_HUB_D + 2 * CLEARANCE,
        ),
        cylinder((axis_x, arm_in - 0.5, 0), (0, 1, 0), BRACKET_ARM + 1, HORN_SCREW_CLEARANCE_D),
    ]
    for sx in (-1.0, 1.0):
        cuts.append(
            cylinder(
                (axis_x + sx * HORN_HOLE_RADIUS, arm_in - 0.5, 0),
                (0, 1, 0),
                BRACKET_ARM + 1,
                HORN_SCREW_PILOT_D,
            )
        )
    return union([plate, arm]) - union(cuts)


def active_hinge() -> PartGeometry:
    """Servo frame and bracket of the active hinge, at the servo's neutral (rest) angle."""
    t = PartType.ACTIVE_HINGE
    x, y, _ = box_mm(t)
    axis_x = -x / 2 + axis_offset_mm(t)
    # The spline meets the arm: the case top sits one shaft height below the arm.
    case_top = y / 2 - BRACKET_ARM - SERVO_SHAFT_HEIGHT
    frame, parent_dirs, _ = _connector(_servo_frame(axis_x, case_top), t, True, False)
    bracket, _, slots = _connector(_bracket(axis_x), t, False, True)
    pieces = (
        Piece("ActiveHingeFrame", frame, PARENT_FACE_DOWN, "parent plate down, no supports"),
        Piece("ActiveHingeBracket", bracket, FAR_FACE_DOWN, "far plate down, no supports"),
    )
    return PartGeometry(t, (), pieces, parent_dirs, slots)


def passive_hinge() -> PartGeometry:
    """The passive hinge: an outer-knuckle leaf (parent side) and a middle-knuckle leaf."""
    t = PartType.PASSIVE_HINGE
    x, y, z = box_mm(t)
    axis_x = -x / 2 + axis_offset_mm(t)
    r = z / 2
    mid = y / 4
    outer_in = mid + KNUCKLE_GAP
    if axis_x - r < -x / 2 + PLATE + CLEARANCE or axis_x + r > x / 2 - PLATE - CLEARANCE:
        raise ValueError("passive hinge: the knuckles reach the plates")
    pin_cuts = [
        cylinder((axis_x, -y / 2 - 1, 0), (0, 1, 0), y + 2, HINGE_PIN_CLEARANCE_D),
        cylinder((axis_x, y / 2 + 1, 0), (0, -1, 0), HINGE_PIN_COUNTERBORE + 1, HINGE_PIN_HEAD_D),
        cylinder((axis_x, -y / 2 - 1, 0), (0, 1, 0), HINGE_PIN_COUNTERBORE + 1, HINGE_PIN_NUT_D, 6),
    ]
    parent_leaf = [box((-x / 2, -y / 2, -z / 2), (-x / 2 + PLATE, y / 2, z / 2))]
    for sy in (-1.0, 1.0):
        lo, hi = sorted((sy * outer_in, sy * y / 2))
        parent_leaf.append(box((-x / 2 + PLATE - 0.1, lo, -z / 2), (axis_x, hi, z / 2)))
        parent_leaf.append(cylinder((axis_x, lo, 0), (0, 1, 0), hi - lo, 2 * r))
    leaf_a = union(parent_leaf) - union(pin_cuts)
    # The middle leaf: its web has a window that lets the cable out beside the pin.
    leaf_b = union(
        [
            box((x / 2 - PLATE, -y / 2, -z / 2), (x / 2, y / 2, z / 2)),
            box((axis_x, -mid, -z / 2), (x / 2 - PLATE + 0.1, mid, z / 2)),
            cylinder((axis_x, -mid, 0), (0, 1, 0), 2 * mid, 2 * r),
        ]
    )
    half = SCREW_PITCH_RADIUS - SCREW_CLEARANCE_D / 2 - MIN_WALL
    window = box((axis_x + r + MIN_WALL, -half, -z / 2 - 1), (x / 2 - PLATE, half, z / 2 + 1))
    leaf_b = leaf_b - union([*pin_cuts, window])
    leaf_a, parent_dirs, _ = _connector(leaf_a, t, True, False)
    leaf_b, _, slots = _connector(leaf_b, t, False, True)
    pieces = (
        Piece("PassiveHingeOuterLeaf", leaf_a, PARENT_FACE_DOWN, "plate down, no supports"),
        Piece("PassiveHingeMiddleLeaf", leaf_b, FAR_FACE_DOWN, "plate down, no supports"),
    )
    return PartGeometry(t, (), pieces, parent_dirs, slots)
