"""The bill of materials and the print estimates of a plan.

Filament: the layer model of production/filament.py (what Slic3r extrudes with the pack's
slic3r.ini; within 10 % of Slic3r's own figure, tests/production). Mass = extruded volume x
PLA density. Time = extruded volume / an effective volumetric rate that includes travel and
layer changes (EFFECTIVE_RATE_MM3_S, what a stock bed-slinger with a 0.4 mm nozzle averages at
0.2 mm layers; a fast printer halves the time).
"""

from __future__ import annotations

from dataclasses import dataclass

from genome.parts import MG90S, PartType
from hardware.cad.dims import (
    BATTERY,
    HINGE_PIN_LENGTH,
    MARKER_PAPER,
    MARKER_SIDE,
    PI_BOARDS,
    SCREW_LENGTH,
)
from hardware.cad.model import Piece
from hardware.hat.bom import hat_bom
from production.filament import extruded_mm3
from production.plan import OWN_LEAD_SEGMENTS, UNCOLOURED, Plan, PrintedItem

PLA_DENSITY_G_MM3 = 1.24e-3  # 1.24 g/cm3
EFFECTIVE_RATE_MM3_S = 6.0
LID_SCREWS = 4
MARKER_DICTIONARY = "DICT_4X4_50"


@dataclass(frozen=True)
class Estimate:
    """Filament and time for one piece (one copy)."""

    volume_mm3: float
    extruded_mm3: float
    mass_g: float
    time_s: float


def estimate_piece(piece: Piece) -> Estimate:
    """The filament model applied to one piece."""
    volume = float(piece.solid.volume())
    extruded = extruded_mm3(piece)
    return Estimate(volume, extruded, extruded * PLA_DENSITY_G_MM3, extruded / EFFECTIVE_RATE_MM3_S)


@dataclass(frozen=True)
class BomLine:
    """One line of the bill of materials."""

    category: str
    item: str
    quantity: int
    colour: str = ""
    file: str = ""
    part_ids: tuple[str, ...] = ()
    note: str = ""


def colour_folder(colour: str) -> str:
    """The build pack's folder for a colour: blue, hex-aabbcc, any-colour."""
    if colour == UNCOLOURED:
        return "any-colour"
    if colour.startswith("#"):
        return "hex-" + colour[1:]
    return colour.lower()


def stl_path(item: PrintedItem) -> str:
    """Where an item's STL lives in the pack."""
    return f"{colour_folder(item.colour)}/{item.piece.name}.stl"


def marker_file(marker_id: int) -> str:
    """File name of the marker image."""
    return f"marker-{MARKER_DICTIONARY}-{marker_id}.png"


def _printed(plan: Plan) -> list[BomLine]:
    return [
        BomLine(
            "printed",
            item.piece.name,
            item.count,
            item.colour,
            stl_path(item),
            item.part_ids,
            item.piece.note,
        )
        for item in plan.items
    ]


def _servos(plan: Plan) -> list[BomLine]:
    """The servos, and an extension lead for every hinge more than one segment out."""
    if not plan.wiring:
        return []
    lines = [
        BomLine(
            "servo",
            MG90S.model,
            len(plan.wiring),
            part_ids=tuple(w.hinge_id for w in plan.wiring),
            note="metal gear, with its horns and screws; set to neutral before fitting",
        )
    ]
    by_length: dict[int, list[str]] = {}
    for w in plan.wiring:
        if w.extension_mm is not None:
            by_length.setdefault(w.extension_mm, []).append(w.hinge_id)
    lines += [
        BomLine(
            "cable",
            f"Servo extension lead {length} mm (3-pin, male to female)",
            len(ids),
            part_ids=tuple(ids),
            note=f"hinges more than {OWN_LEAD_SEGMENTS} segment from the core; the "
            "extension alone covers the cable's way back to the core",
        )
        for length, ids in sorted(by_length.items())
    ]
    return lines


def _sensors(plan: Plan) -> list[BomLine]:
    """Touch switches, and the light sensor the robot.toml reads (it follows the body)."""
    touch = [p.id for p in plan.body.parts() if p.type is PartType.TOUCH_SENSOR]
    light = [p.id for p in plan.body.parts() if p.type is PartType.LIGHT_SENSOR]
    lines = []
    if touch:
        lines.append(
            BomLine("electronics", "Micro switch 12 x 6 mm", 2 * len(touch), part_ids=tuple(touch))
        )
    if light:
        lines.append(
            BomLine(
                "electronics",
                "BH1750 light sensor breakout (GY-302) with a 4-pin JST-PH lead",
                len(light),
                part_ids=tuple(light),
                note="to the hat's J5 (GND, 3V3, SDA, SCL), ADDR low (0x23): robot.toml reads "
                "light = bh1750",
            )
        )
    else:
        lines.append(
            BomLine(
                "electronics",
                "Photocell (LDR, 5 mm) with a 2-pin JST-PH lead",
                1,
                note="to the hat's J4, facing up: robot.toml reads light = pcf8591",
            )
        )
    return lines


def _electronics(plan: Plan) -> list[BomLine]:
    """The boards, the battery and what the hat's connectors lead to off the board."""
    board = PI_BOARDS[plan.board]
    return [
        BomLine("electronics", board.name, 1, note="in the core, on the standoffs"),
        BomLine(
            "electronics",
            "microSD card, 16 GB or more (A1)",
            1,
            note="Raspberry Pi OS Lite (64-bit), docs/robot-setup.md",
        ),
        BomLine(
            "electronics",
            "Robot hat PCB (hardware/hat-pcb)",
            1,
            note="its components are the 'hat' lines (make hardware: fab/bom.csv)",
        ),
        BomLine(
            "electronics",
            "2S LiPo 1000 mAh",
            1,
            note=f"at most {BATTERY[0]:.0f} x {BATTERY[1]:.0f} x {BATTERY[2]:.0f} mm, with a "
            "hook-and-loop strap",
        ),
        BomLine(
            "electronics",
            "XT30 pigtail (female), 16 AWG",
            1,
            note="battery to the hat's J2 screw terminal",
        ),
        BomLine(
            "electronics",
            "Miniature on/off switch with a 2-pin lead",
            1,
            note="to the hat's J3 (it switches signal current only)",
        ),
        BomLine(
            "electronics",
            "Common-anode RGB LED, 5 mm, with a 4-pin lead",
            1,
            note="status LED on the shell, to the hat's J6 (1 anode, 2 red, 3 green, 4 blue)",
        ),
        *_sensors(plan),
    ]


def _hat() -> list[BomLine]:
    """The hat's own components, as KiCad's BOM of hardware/hat-pcb lists them."""
    return [
        BomLine(
            "hat",
            line.value,
            line.quantity,
            part_ids=line.refs,
            note=f"{line.description}; {line.footprint}" + (f"; {line.note}" if line.note else ""),
        )
        for line in hat_bom()
    ]


def _fasteners(plan: Plan) -> list[BomLine]:
    screws = sum(c.screws for c in plan.connections) + LID_SCREWS
    lines = [
        BomLine(
            "fasteners",
            f"M2 x {SCREW_LENGTH:.0f} self-tapping pan head screw",
            screws,
            note=f"connectors ({screws - LID_SCREWS}) and the lid ({LID_SCREWS})",
        ),
        BomLine(
            "fasteners",
            "M2.5 x 6 self-tapping screw",
            len(PI_BOARDS[plan.board].holes),
            note="Pi to standoffs",
        ),
    ]
    passive = [p.id for p in plan.body.parts() if p.type is PartType.PASSIVE_HINGE]
    if passive:
        lines.append(
            BomLine(
                "fasteners",
                f"M3 x {HINGE_PIN_LENGTH:.0f} screw + M3 nut",
                len(passive),
                part_ids=tuple(passive),
                note="hinge pin",
            )
        )
    glued = [c.child.id for c in plan.connections if c.screws == 0]
    if glued:
        lines.append(
            BomLine(
                "fasteners",
                "CA glue",
                1,
                part_ids=tuple(glued),
                note="joints with no common screw holes",
            )
        )
    return lines


def _marker_and_tools(plan: Plan) -> list[BomLine]:
    return [
        BomLine(
            "marker",
            f"ArUco {MARKER_DICTIONARY} id {plan.marker_id}",
            1,
            file=marker_file(plan.marker_id),
            note=f"print at 100 %: black square {MARKER_SIDE:.0f} mm on "
            f"{MARKER_PAPER:.0f} mm matte paper",
        ),
        BomLine(
            "tools",
            "2S LiPo balance charger (XT30)",
            1,
            note="one per bench will do; charge at 1 A at most, on a fireproof mat, attended",
        ),
    ]


def bill_of_materials(plan: Plan) -> list[BomLine]:
    """Printed parts by colour, servos and their leads, electronics, the hat's components,
    fasteners, the marker and the charger."""
    return [
        *_printed(plan),
        *_servos(plan),
        *_electronics(plan),
        *_hat(),
        *_fasteners(plan),
        *_marker_and_tools(plan),
    ]


@dataclass(frozen=True)
class PrintTotals:
    """Filament and time for the whole robot."""

    mass_g: float
    time_s: float
    per_item: tuple[tuple[PrintedItem, Estimate], ...]


def print_totals(plan: Plan) -> PrintTotals:
    """The estimates summed over every printed copy."""
    per_item = tuple((item, estimate_piece(item.piece)) for item in plan.items)
    mass = sum(e.mass_g * item.count for item, e in per_item)
    time = sum(e.time_s * item.count for item, e in per_item)
    return PrintTotals(mass, time, per_item)
