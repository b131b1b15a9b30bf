"""The core: a housing for a Raspberry Pi with the hat and the battery, and a lid that carries
the tracking marker.

Layout (top view, +x right, +y back): the Pi lies along x against the front wall (-y), its
USB-C side facing that wall; the battery stands on its long thin side in the strip behind it.
The four side walls carry connector pads (PLATE thick around the "+"); the lid is screwed to
four chamfered corner posts above the Pi stack, so it needs no supports either.
"""

from __future__ import annotations

from genome.parts import PartType, spec
from hardware.cad.connector import (
    box_inside,
    cable_hole_fits,
    face_holes,
    fitting_directions,
    slot_face,
)
from hardware.cad.dims import (
    BATTERY,
    BATTERY_STRAP,
    CLEARANCE,
    DEFAULT_PI,
    LID_SCREW_POST,
    LID_THICKNESS,
    MARKER_PAPER,
    MARKER_RECESS_DEPTH,
    PI_BOARDS,
    PI_SCREW_PILOT_D,
    PI_STACK_H,
    PI_STANDOFF_D,
    PI_STANDOFF_H,
    PLATE,
    POWER_LEAD_OPENING,
    SCREW_CLEARANCE_D,
    SCREW_LENGTH,
    SCREW_PILOT_D,
    SCREW_PITCH_RADIUS,
    USB_C_CENTRE_ABOVE_STANDOFF,
    USB_C_FROM_BOARD_END,
    USB_C_OPENING,
    WALL,
    PiBoard,
    box_mm,
)
from hardware.cad.model import FLAT, PartGeometry, Piece
from hardware.cad.solids import Solid, box, centred_box, cylinder, hull, placed, rotation_to, union

# Half side of the square pad behind each connector: the "+" with a wall around it.
PAD_HALF = SCREW_PITCH_RADIUS + SCREW_CLEARANCE_D / 2 + WALL


def pi_board(name: str) -> PiBoard:
    """A supported Pi board by short name (pi3, pi4, zero2); ValueError lists them."""
    try:
        return PI_BOARDS[name]
    except KeyError:
        raise ValueError(f"unknown Pi board {name!r}; known: {', '.join(PI_BOARDS)}") from None


def board_origin(board: PiBoard) -> tuple[float, float]:
    """Where the board's corner (hole coordinates' origin) sits in the core's frame (mm)."""
    _x, y, _ = box_mm(PartType.CORE)
    return (-board.length / 2, -y / 2 + PLATE + CLEARANCE)


def _lid_post_centres() -> list[tuple[float, float]]:
    x, y, _ = box_mm(PartType.CORE)
    c = x / 2 - WALL - LID_SCREW_POST / 2
    d = y / 2 - WALL - LID_SCREW_POST / 2
    return [(sx * c, sy * d) for sx in (-1, 1) for sy in (-1, 1)]


def _housing(board: PiBoard) -> tuple[Solid, dict[int, frozenset[int]]]:
    t = PartType.CORE
    x, y, z = box_mm(t)
    inside = box_inside((x, y, z))
    bottom, top = -z / 2, z / 2 - LID_THICKNESS
    floor = bottom + WALL
    shell = box((-x / 2, -y / 2, bottom), (x / 2, y / 2, top))
    shell = shell - box(
        (-x / 2 + WALL, -y / 2 + WALL, floor), (x / 2 - WALL, y / 2 - WALL, top + 1)
    )
    adds: list[Solid] = []
    slots: dict[int, frozenset[int]] = {}
    cuts: list[Solid] = []
    for s in spec(t).child_slots:
        face = slot_face(t, s)
        frame = rotation_to([face.u, face.v, face.normal])
        adds.append(
            placed(box((-PAD_HALF, -PAD_HALF, -PLATE), (PAD_HALF, PAD_HALF, 0)), frame, face.centre)
        )
        dirs = fitting_directions(face, inside)
        slots[s] = dirs
        cuts.append(face_holes(face, dirs, pilot=True, cable=cable_hole_fits(face, inside)))
    # Pi standoffs with M2.5 pilot holes.
    ox, oy = board_origin(board)
    for hx, hy in board.holes:
        adds.append(
            cylinder((ox + hx, oy + hy, floor - 0.5), (0, 0, 1), PI_STANDOFF_H + 0.5, PI_STANDOFF_D)
        )
        cuts.append(
            cylinder((ox + hx, oy + hy, floor), (0, 0, 1), PI_STANDOFF_H + 1, PI_SCREW_PILOT_D)
        )
    # Lid posts: hanging in the corners above the Pi stack, chamfered 45 degrees underneath.
    stack_top = floor + PI_STANDOFF_H + PI_STACK_H
    post_depth = SCREW_LENGTH - LID_THICKNESS + 1
    for cx, cy in _lid_post_centres():
        sx = 1.0 if cx > 0 else -1.0
        sy = 1.0 if cy > 0 else -1.0
        corner = (cx + sx * LID_SCREW_POST / 2, cy + sy * LID_SCREW_POST / 2)
        head = centred_box(
            (cx, cy, top - post_depth / 2), (LID_SCREW_POST, LID_SCREW_POST, post_depth)
        )
        foot = centred_box(
            (corner[0] - sx * 0.5, corner[1] - sy * 0.5, top - post_depth - LID_SCREW_POST / 2),
            (1.0, 1.0, LID_SCREW_POST),
        )
        post = hull([head, foot])
        if post.bounding_box()[2] < stack_top:
            raise ValueError("core: the lid posts reach down into the Pi stack")
        adds.append(post)
        cuts.append(cylinder((cx, cy, top + 0.5), (0, 0, -1), post_depth, SCREW_PILOT_D))
    # Cable openings: the Pi's USB-C in the front wall, the battery lead in the right wall.
    uw, uh = USB_C_OPENING
    usb_z = floor + PI_STANDOFF_H + USB_C_CENTRE_ABOVE_STANDOFF
    cuts.append(centred_box((ox + USB_C_FROM_BOARD_END, -y / 2, usb_z), (uw, 4 * WALL, uh)))
    strip_lo = oy + board.width + CLEARANCE
    strip_hi = y / 2 - WALL
    battery_y = (strip_lo + strip_hi) / 2
    if strip_hi - strip_lo < BATTERY[1] + 2 * CLEARANCE:
        raise ValueError(f"core: the battery strip ({strip_hi - strip_lo:.1f} mm) is too narrow")
    pw, ph = POWER_LEAD_OPENING
    cuts.append(centred_box((x / 2, battery_y, floor + ph / 2 + WALL), (4 * WALL, pw, ph)))
    # Two floor slots for the battery strap.
    sw, sh = BATTERY_STRAP
    for sx in (-1, 1):
        cuts.append(centred_box((sx * BATTERY[0] / 4, battery_y, bottom), (sw, sh, 4 * WALL)))
    solid = union([shell, *adds]) - union(cuts)
    return solid, slots


def _lid() -> Solid:
    x, y, z = box_mm(PartType.CORE)
    lid = box((-x / 2, -y / 2, z / 2 - LID_THICKNESS), (x / 2, y / 2, z / 2))
    side = MARKER_PAPER + 2 * CLEARANCE
    lid = lid - centred_box((0, 0, z / 2), (side, side, 2 * MARKER_RECESS_DEPTH))
    holes = [
        cylinder((cx, cy, z / 2 + 0.5), (0, 0, -1), LID_THICKNESS + 1, SCREW_CLEARANCE_D)
        for cx, cy in _lid_post_centres()
    ]
    return lid - union(holes)


def core(board_name: str = DEFAULT_PI) -> PartGeometry:
    """Housing and lid for a Pi 3, Pi 4 or Zero 2 (standoffs at that board's holes)."""
    board = pi_board(board_name)
    housing, slots = _housing(board)
    pieces = (
        Piece("CoreHousing", housing, FLAT, "open top up, no supports"),
        Piece("CoreLid", _lid(), FLAT, "marker recess up"),
    )
    return PartGeometry(PartType.CORE, (), pieces, frozenset(), slots)
