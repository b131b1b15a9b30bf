"""Every CAD dimension in one place, in millimetres (the STL unit).

Part boxes, the connector face and the servo come from genome/parts.py (metres there,
converted here once); the rest are FDM and hardware constants with their reasons. No other
module of hardware.cad writes a dimension by hand.
"""

from __future__ import annotations

from dataclasses import dataclass

from genome.parts import CONNECTOR_FACE_M, MG90S, PartType, part_size, spec

MM_PER_M = 1000.0

Mm3 = tuple[float, float, float]


def box_mm(part_type: PartType, params: tuple[float, ...] = ()) -> Mm3:
    """A part's catalogue box (x, y, z) in mm, parameters applied."""
    x, y, z = part_size(part_type, params)
    return (x * MM_PER_M, y * MM_PER_M, z * MM_PER_M)


def axis_offset_mm(part_type: PartType) -> float:
    """Distance of a hinge's axis from its parent-facing face, mm."""
    return spec(part_type).axis_offset * MM_PER_M


# --- FDM -----------------------------------------------------------------------------------
# Clearance per side between parts that slide or sit in each other (0.2-0.3 mm is usual for a
# 0.4 mm nozzle; 0.25 mm lets a servo or a board drop in without sanding).
CLEARANCE = 0.25
# Thinnest wall any part may have: three 0.4 mm perimeters.
MIN_WALL = 1.2
# Ordinary shell wall (six 0.4 mm perimeters) and the floor of open shells.
WALL = 2.4
# A connector plate is thicker: it takes the screws' threads.
PLATE = 4.0
# Segments of a full circle for holes and pins (fine enough for 0.1 mm on 3 mm holes).
CIRCLE_SEGMENTS = 32

# --- Connector: every joining face ------------------------------------------------------
CONNECTOR_FACE = CONNECTOR_FACE_M * MM_PER_M
# Four M2 screws in a "+" on the face axes: 4-fold symmetric, so a child fits in any of its
# four orientations; the clearance holes centre the child within CLEARANCE.
SCREW_NOMINAL = 2.0
SCREW_PITCH_RADIUS = 7.0
SCREW_CLEARANCE_D = SCREW_NOMINAL + 2 * CLEARANCE
# Self-tapping M2 into PLA: a 1.6 mm pilot in the parent's plate.
SCREW_PILOT_D = 1.6
# M2 x 8 pan head: through the child's plate, 4 mm into the parent's plate.
SCREW_LENGTH = 8.0
SCREW_HEAD_D = 3.8
SCREW_HEAD_H = 1.6
# Cable hole at the face centre: passes a 3-pin servo plug (2.5 x 7.5 mm, 7.9 mm diagonal).
CABLE_HOLE_D = 8.0

# --- Servo: TowerPro MG90S ----------------------------------------------------------------
# Body length (along the horn arm), width, height (base to the top of the case) from the
# catalogue; the rest from the common MG90S drawing (check yours: clones differ by ~0.5 mm).
SERVO_LENGTH, SERVO_WIDTH, SERVO_HEIGHT = MG90S.body_mm
SERVO_TAB_SPAN = 32.5  # over both mounting tabs
SERVO_TAB_THICKNESS = 2.5
SERVO_TAB_BOTTOM = 18.5  # tab underside above the case base
SERVO_TAB_HOLE_INSET = 2.3  # tab screw centre from the tab's end
SERVO_SHAFT_INSET = 5.9  # output shaft centre from the case end nearest to it
SERVO_SHAFT_HEIGHT = 4.0  # spline top above the case top
SERVO_HORN_THICKNESS = 2.0
SERVO_HORN_HUB_D = 7.5
SERVO_TAB_SCREW_PILOT_D = 1.6  # the servo's own 2 mm tab screws
SERVO_TAB_SCREW_DEPTH = 3.5  # pilot depth for the tab screws (M2 x 6 through a 2.5 mm tab)
HORN_SCREW_CLEARANCE_D = 2.4
HORN_SCREW_PILOT_D = 1.4  # the horn's own small self-tapping screws
HORN_HOLE_RADIUS = 7.0  # horn screw holes from the shaft, both sides (double-arm horn)
HORN_RECESS_DEPTH = 1.0
CRADLE_WALL = WALL  # around the servo's case
BRACKET_ARM = 3.0  # the horn-side arm of the hinge's child bracket
CABLE_CHANNEL_W = 5.0  # servo cable channel from the pocket to the connector's cable hole
CABLE_CHAMBER_LEN = 6.0  # room behind the cable hole to turn the plug

# --- Raspberry Pi boards in the core ------------------------------------------------------


@dataclass(frozen=True)
class PiBoard:
    """A Raspberry Pi's board outline and mounting holes (mm, from the board's corner)."""

    name: str
    length: float
    width: float
    holes: tuple[tuple[float, float], ...]


# Pi 3 B(+)/4 B: 85.6 x 56.5 mm, holes 58 x 49 mm from (3.5, 3.5); Zero 2 W: 65 x 30 mm,
# holes 58 x 23 mm. M2.5 holes.
_PI_HOLES_58_49 = ((3.5, 3.5), (61.5, 3.5), (3.5, 52.5), (61.5, 52.5))
PI_BOARDS: dict[str, PiBoard] = {
    "pi4": PiBoard("Raspberry Pi 4 B", 85.6, 56.5, _PI_HOLES_58_49),
    "pi3": PiBoard("Raspberry Pi 3 B+", 85.6, 56.5, _PI_HOLES_58_49),
    "zero2": PiBoard(
        "Raspberry Pi Zero 2 W", 65.0, 30.0, ((3.5, 3.5), (61.5, 3.5), (3.5, 26.5), (61.5, 26.5))
    ),
}
DEFAULT_PI = "pi4"
PI_STANDOFF_D = 6.0
PI_STANDOFF_H = 5.0
PI_SCREW_PILOT_D = 2.2  # M2.5 self-tapping
# Stack height above the standoffs: board, hat and the USB/Ethernet block (docs/parts.md).
PI_STACK_H = 30.0
# 2S 1000 mAh LiPo, stood on its long thin side in the strip beside the Pi.
BATTERY = (70.0, 18.0, 35.0)
BATTERY_STRAP = (3.0, 12.0)  # slots for a hook-and-loop strap: width x height
USB_C_OPENING = (12.0, 7.5)  # Pi 4 power/USB-C access, width x height
USB_C_FROM_BOARD_END = 11.2
USB_C_CENTRE_ABOVE_STANDOFF = 3.0  # board (1.4 mm) plus half the plug's height
POWER_LEAD_OPENING = (10.0, 6.0)  # battery lead and charge plug

# --- Core lid and the tracking marker -----------------------------------------------------
LID_THICKNESS = 3.0
LID_SCREW_POST = 8.0  # square corner posts of the housing that take the lid screws
# The printed ArUco marker: its black square (what the arena's size setting measures) and the
# white margin around it that the detector needs; the paper square is glued in a recess.
MARKER_SIDE = 70.0
MARKER_MARGIN = 5.0
MARKER_PAPER = MARKER_SIDE + 2 * MARKER_MARGIN
MARKER_RECESS_DEPTH = 0.8
# The arena's floor reference markers (docs/arena-setup.md): the tracker takes these ids for
# the floor frame and never as robots, so no robot may wear one.
REFERENCE_MARKER_IDS = (40, 41, 42, 43)

# --- Sensors ------------------------------------------------------------------------------
SENSOR_WALL = 1.6
# Touch sensor: two 12 x 6 mm micro switches side by side (RoboGen's two binary inputs).
MICROSWITCH = (12.8, 5.8, 6.5)  # length, width, height

# --- Passive hinge ------------------------------------------------------------------------
HINGE_PIN_D = 3.0  # an M3 screw as the pin
HINGE_PIN_CLEARANCE_D = HINGE_PIN_D + 2 * CLEARANCE
HINGE_PIN_HEAD_D = 5.5 + 2 * CLEARANCE  # M3 pan/cap head, counterbored
HINGE_PIN_NUT_D = 6.35 + 2 * CLEARANCE  # M3 nut across corners, hexagonal pocket
HINGE_PIN_COUNTERBORE = 3.0
HINGE_PIN_LENGTH = 35.0  # M3 x 35: head and nut sunk in the outer knuckles
KNUCKLE_GAP = 0.5  # axial play between knuckles


def thinnest_design_walls() -> dict[str, float]:
    """The thinnest walls the construction parameters leave (mm): the conservative check."""
    _, bar_y, bar_z = box_mm(PartType.PARAMETRIC_JOINT)
    _, light_y, _ = box_mm(PartType.LIGHT_SENSOR)
    _, _, passive_z = box_mm(PartType.PASSIVE_HINGE)
    return {
        "shell wall": WALL,
        "sensor wall": SENSOR_WALL,
        "servo cradle wall": CRADLE_WALL,
        "lid under the marker recess": LID_THICKNESS - MARKER_RECESS_DEPTH,
        "screw hole to the light sensor's edge": light_y / 2
        - SCREW_PITCH_RADIUS
        - SCREW_CLEARANCE_D / 2,
        "screw hole to the passive hinge's edge": passive_z / 2
        - SCREW_PITCH_RADIUS
        - SCREW_CLEARANCE_D / 2,
        "screw hole to cable hole": SCREW_PITCH_RADIUS - SCREW_CLEARANCE_D / 2 - CABLE_HOLE_D / 2,
        "bar screw hole to the bar's faces": bar_z / 2 - SCREW_CLEARANCE_D / 2,
        "bar screw hole to the bar's edge": bar_y / 2 - SCREW_PITCH_RADIUS - SCREW_CLEARANCE_D / 2,
    }
