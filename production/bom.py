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
from production.filament import extruded_mm3
from production.plan import UNCOLOURED, Plan, PrintedItem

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


def bill_of_materials(plan: Plan) -> list[BomLine]:
    """Printed parts by colour, servos, electronics, fasteners and the marker."""
    lines = [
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
    hinges = [w.hinge_id for w in plan.wiring]
    if hinges:
        lines.append(
            BomLine(
                "servo",
                MG90S.model,
                len(hinges),
                part_ids=tuple(hinges),
                note="metal gear, with its horns and screws; set to neutral before fitting",
            )
        )
    board = PI_BOARDS[plan.board]
    lines += [
        BomLine("electronics", board.name, 1, note="in the core, on the standoffs"),
        BomLine(
            "electronics", "Robot hat (hardware/hat-pcb)", 1, note="PCA9685 servo driver, MPU-6050"
        ),
        BomLine(
            "electronics",
            "2S LiPo 1000 mAh",
            1,
            note=f"at most {BATTERY[0]:.0f} x {BATTERY[1]:.0f} x {BATTERY[2]:.0f} mm, with a strap",
        ),
    ]
    touch = [p.id for p in plan.body.parts() if p.type is PartType.TOUCH_SENSOR]
    light = [p.id for p in plan.body.parts() if p.type is PartType.LIGHT_SENSOR]
    if touch:
        lines.append(
            BomLine("electronics", "Micro switch 12 x 6 mm", 2 * len(touch), part_ids=tuple(touch))
        )
    if light:
        lines.append(
            BomLine(
                "electronics",
                "Light sensor board (BH1750 or photocell)",
                len(light),
                part_ids=tuple(light),
            )
        )
    screws = sum(c.screws for c in plan.connections) + LID_SCREWS
    lines.append(
        BomLine(
            "fasteners",
            f"M2 x {SCREW_LENGTH:.0f} self-tapping pan head screw",
            screws,
            note=f"connectors ({screws - LID_SCREWS}) and the lid ({LID_SCREWS})",
        )
    )
    lines.append(
        BomLine(
            "fasteners", "M2.5 x 6 self-tapping screw", len(board.holes), note="Pi to standoffs"
        )
    )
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
    lines.append(
        BomLine(
            "marker",
            f"ArUco {MARKER_DICTIONARY} id {plan.marker_id}",
            1,
            file=marker_file(plan.marker_id),
            note=f"print at 100 %: black square {MARKER_SIDE:.0f} mm on "
            f"{MARKER_PAPER:.0f} mm matte paper",
        )
    )
    return lines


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
