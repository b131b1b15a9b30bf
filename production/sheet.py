"""The assembly sheet's content, once, for both the HTML and the PDF."""

from __future__ import annotations

from dataclasses import dataclass

from genome.parts import MG90S
from hardware.cad.dims import CLEARANCE, MARKER_PAPER, MARKER_SIDE
from production.bom import (
    EFFECTIVE_RATE_MM3_S,
    MARKER_DICTIONARY,
    BomLine,
    PrintTotals,
    marker_file,
)
from production.plan import OWN_LEAD_SEGMENTS, Plan
from production.print_settings import PRINT_SETTINGS, SLICER_CONFIG_FILE


@dataclass(frozen=True)
class Table:
    """A table: header and rows of text."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class Section:
    """A titled part of the sheet: paragraphs, then an optional numbered list (each item with
    its picture, a path in the pack, when `pictures` is given) and table."""

    title: str
    paragraphs: tuple[str, ...] = ()
    numbered: tuple[str, ...] = ()
    pictures: tuple[str, ...] = ()
    table: Table | None = None


def _minutes(seconds: float) -> str:
    hours, minutes = divmod(round(seconds / 60), 60)
    return f"{hours} h {minutes:02d} min"


def _what(hat_note: str) -> str:
    """A hat line's description and footprint, without the per-part uses (bom.csv has them)."""
    return "; ".join(hat_note.split("; ")[:2])


def sections(
    plan: Plan, bom: list[BomLine], totals: PrintTotals, pictures: tuple[str, ...]
) -> list[Section]:
    """Every section after the drawing, in reading order; `pictures` are the build steps'."""
    neutral_us = MG90S.neutral_pulse_us
    out = [
        Section(
            "Bill of materials",
            (
                "Printed parts are grouped by colour; each STL is printed 'quantity' times. "
                "The hat's own components follow in their own table; bom.csv has every line.",
            ),
            table=Table(
                ("category", "item", "qty", "colour", "file", "used by", "note"),
                tuple(
                    (
                        b.category,
                        b.item,
                        str(b.quantity),
                        b.colour,
                        b.file,
                        " ".join(b.part_ids),
                        "" if b.category == "printed" else b.note,
                    )
                    for b in bom
                    if b.category != "hat"
                ),
            ),
        ),
        Section(
            "The hat's components (hardware/hat-pcb)",
            (
                "What the hat's KiCad BOM lists (`make hardware` writes it to fab/bom.csv for "
                "an assembly service; bom.csv here adds each part's use): solder jumpers and "
                "the test point are copper only.",
            ),
            table=Table(
                ("refs", "qty", "value", "what, footprint"),
                tuple(
                    (" ".join(b.part_ids), str(b.quantity), b.item, _what(b.note))
                    for b in bom
                    if b.category == "hat"
                ),
            ),
        ),
        Section(
            "Printing",
            (
                f"{PRINT_SETTINGS.words()}: every STL is already lying on its printing face. "
                f"{SLICER_CONFIG_FILE} holds these settings for Slic3r (PrusaSlicer imports "
                f"it too). Holes carry {CLEARANCE} mm clearance per side; if a servo or screw "
                f"does not fit, calibrate the printer's flow rather than scaling the parts.",
                f"Estimated filament: {totals.mass_g:.0f} g of PLA (a layer-by-layer model of "
                f"what Slic3r extrudes with {SLICER_CONFIG_FILE}, production/filament.py); "
                f"print time about {_minutes(totals.time_s)} (volumetric model at "
                f"{EFFECTIVE_RATE_MM3_S:.0f} mm3/s, see production/bom.py).",
            ),
            table=Table(
                ("file", "qty", "g each", "time each"),
                tuple(
                    (
                        f"{item.colour}/{item.piece.name}",
                        str(item.count),
                        f"{e.mass_g:.1f}",
                        _minutes(e.time_s),
                    )
                    for item, e in totals.per_item
                ),
            ),
        ),
        Section(
            "Servo neutral (before fixing any bracket)",
            (
                f"Every hinge is built at its neutral angle, the rest pose of the drawing. "
                f"Put the Pi, hat and battery in the core, plug each servo into its channel "
                f"(wiring table) and run `tol-firmware selftest --config robot.toml --move`: "
                f"after a slow sweep it holds every servo in the T pose, {neutral_us:.0f} us "
                f"(0 deg), until you press Enter. A servo tester at {neutral_us:.0f} "
                f"us does the same. Only then press the horn on the spline so the bracket is "
                f"straight in line with the frame, and fix it with the horn screw and the two "
                f"horn screws into the bracket's arm.",
            ),
        ),
        Section(
            "Build steps (tree order, from the core outwards)",
            (
                "Screw each child's parent plate to its parent's slot: the screw heads go "
                "inside the child (reach them before the child's own children go on; for a "
                "hinge, fix its child to the bracket or middle leaf before the bracket goes "
                "on the horn or the pin goes in). Route each servo cable through the "
                "connectors' centre holes back to the core, tying it where it crosses a joint.",
                "Each step's picture shows the robot as built so far from the front right, "
                "the part the step adds in orange.",
            ),
            numbered=tuple(s.text for s in plan.steps),
            pictures=pictures,
        ),
        Section(
            "Wiring: hinge -> servo channel",
            (
                "Channels follow the active hinges depth-first from the core: the order of "
                "the brain's outputs and of robot.toml's servos. A hinge fixed straight to "
                f"the core ({OWN_LEAD_SEGMENTS} segment: one connection of the body tree) "
                "reaches the hat with its own lead; one further out gets the extension lead "
                "that alone covers its way back through the parts to the core.",
            ),
            table=Table(
                ("hinge", "channel", "segments", "route to the core", "lead"),
                tuple(
                    (
                        w.hinge_id,
                        str(w.channel),
                        str(w.segments),
                        f"{w.route_mm:.0f} mm",
                        w.lead_words,
                    )
                    for w in plan.wiring
                ),
            ),
        ),
        Section(
            "Marker and config",
            (
                f"Print {marker_file(plan.marker_id)} (ArUco {MARKER_DICTIONARY}, id "
                f"{plan.marker_id}) at 100 % on matte paper: the black square must measure "
                f"{MARKER_SIDE:.0f} mm (the paper square {MARKER_PAPER:.0f} mm); measure it and "
                f"glue it into the lid's recess. The last page of the PDF is the marker at scale.",
                "Copy the pack to the Pi and install robot.toml with "
                "`sudo firmware/deploy/install.sh --config robot.toml` (docs/robot-setup.md): "
                "it holds the servo channels in the wiring table's order, marker id "
                f"{plan.marker_id} and the light sensor, and names genome.json, the genome "
                "the robot sends when it mates (installed beside robot.toml).",
            ),
        ),
    ]
    return out
