"""Writes the whole KiCad 9 project of the hat: libraries, tables, project, schematic and board."""

from __future__ import annotations

import json
from pathlib import Path
from types import MappingProxyType

from hardware.hat.board import board_text, route_board
from hardware.hat.circuit import Circuit, build_circuit
from hardware.hat.footprints import all_footprints, kicad_mod
from hardware.hat.schematic import PROJECT, schematic_text
from hardware.hat.symbols import all_symbols, library_text

TITLE = "Triangle of Life robot hat"
REVISION = "1.0"
DATE = "2025-01-01"
TRACK = 0.2
CLEARANCE = 0.2
# Purely cosmetic checks relaxed (documented in the README); every electrical rule stays an error.
SEVERITY_CHANGES = MappingProxyType({"silk_overlap": "ignore", "silk_over_copper": "ignore"})


def project_json() -> dict[str, object]:
    """The `.kicad_pro` contents: design rules, net classes and ERC/DRC severities."""
    return {
        "board": {
            "design_settings": {
                "defaults": {"board_outline_line_width": 0.1, "copper_line_width": 0.2},
                "rule_severities": dict(SEVERITY_CHANGES),
                "rules": {
                    "min_clearance": CLEARANCE,
                    "min_track_width": TRACK,
                    "min_via_diameter": 0.6,
                    "min_through_hole_diameter": 0.3,
                    "min_hole_clearance": 0.25,
                    "min_hole_to_hole": 0.25,
                    "min_copper_edge_clearance": 0.5,
                    "min_silk_clearance": 0.0,
                },
                "track_widths": [0.0, 0.2, 0.5, 1.0, 2.0],
                "via_dimensions": [
                    {"diameter": 0.0, "drill": 0.0},
                    {"diameter": 0.6, "drill": 0.3},
                ],
            }
        },
        "erc": {"rule_severities": {}},
        "libraries": {"pinned_footprint_libs": [], "pinned_symbol_libs": []},
        "meta": {"filename": f"{PROJECT}.kicad_pro", "version": 3},
        "net_settings": {
            "classes": [
                {
                    "name": "Default",
                    "clearance": CLEARANCE,
                    "track_width": TRACK,
                    "via_diameter": 0.6,
                    "via_drill": 0.3,
                    "microvia_diameter": 0.3,
                    "microvia_drill": 0.1,
                    "diff_pair_gap": 0.25,
                    "diff_pair_width": 0.2,
                    "diff_pair_via_gap": 0.25,
                    "wire_width": 6,
                    "bus_width": 12,
                    "line_style": 0,
                    "priority": 2147483647,
                    "pcb_color": "rgba(0, 0, 0, 0.000)",
                    "schematic_color": "rgba(0, 0, 0, 0.000)",
                }
            ],
            "meta": {"version": 4},
        },
        "pcbnew": {"page_layout_descr_file": ""},
        "schematic": {"drawing": {"default_line_thickness": 6.0}, "meta": {"version": 1}},
        "sheets": [],
        "text_variables": {},
    }


def lib_table(kind: str) -> str:
    """`sym-lib-table` or `fp-lib-table` pointing at the project-local `hat` library."""
    if kind == "sym":
        uri = "${KIPRJMOD}/lib/hat.kicad_sym"
        return (
            f'(sym_lib_table\n\t(version 7)\n\t(lib (name "hat")(type "KiCad")(uri "{uri}")'
            '(options "")(descr "Robot hat symbols"))\n)\n'
        )
    uri = "${KIPRJMOD}/lib/hat.pretty"
    return (
        f'(fp_lib_table\n\t(version 7)\n\t(lib (name "hat")(type "KiCad")(uri "{uri}")'
        '(options "")(descr "Robot hat footprints"))\n)\n'
    )


def write_libraries(out: Path) -> list[Path]:
    """The symbol library, the footprint library and both library tables."""
    written = []
    lib = out / "lib"
    pretty = lib / "hat.pretty"
    pretty.mkdir(parents=True, exist_ok=True)
    sym_path = lib / "hat.kicad_sym"
    sym_path.write_text(library_text(list(all_symbols().values())))
    written.append(sym_path)
    for name, fp in all_footprints().items():
        path = pretty / f"{name}.kicad_mod"
        path.write_text(kicad_mod(fp))
        written.append(path)
    for kind in ("sym", "fp"):
        path = out / f"{kind}-lib-table"
        path.write_text(lib_table(kind))
        written.append(path)
    return written


def write_schematic(out: Path, circuit: Circuit) -> Path:
    """The one-sheet schematic."""
    path = out / f"{PROJECT}.kicad_sch"
    path.write_text(schematic_text(circuit, TITLE, REVISION, DATE))
    return path


def write_project(out: Path, circuit: Circuit | None = None) -> list[Path]:
    """Every project file except the board."""
    c = build_circuit() if circuit is None else circuit
    out.mkdir(parents=True, exist_ok=True)
    written = write_libraries(out)
    pro = out / f"{PROJECT}.kicad_pro"
    pro.write_text(json.dumps(project_json(), indent=2) + "\n")
    written += [pro, write_schematic(out, c)]
    return written


def write_board(out: Path, circuit: Circuit) -> tuple[Path, tuple[tuple[str, float, float], ...]]:
    """Place, route and write the board; returns its path and the pads left unrouted."""
    pads, result = route_board(circuit)
    path = out / f"{PROJECT}.kicad_pcb"
    path.write_text(board_text(circuit, pads, result))
    return path, result.missed
