"""The KiCad 9 schematic of a circuit: symbols packed on a sheet, every pin wired to a net label."""

from __future__ import annotations

import math
import uuid
from dataclasses import dataclass
from types import MappingProxyType

from hardware.hat.bom import is_bought
from hardware.hat.circuit import Circuit, Part
from hardware.hat.sexpr import SExpr, Sym, dumps
from hardware.hat.symbols import GRID, Symbol, symbol_sexpr

SCHEMATIC_VERSION = 20250114
PROJECT = "robot-hat"
STUB = 2 * GRID
CHAR = 1.27 * 0.8
PAPERS = (("A3", 420.0, 297.0), ("A2", 594.0, 420.0), ("A1", 841.0, 594.0))
MARGIN = 15.24
SECTION_TITLES = MappingProxyType(
    {
        "header": "Raspberry Pi header",
        "power": "Battery input, protection, switch, buck modules, battery sense",
        "servos": "PCA9685 servo driver, 16 servo headers, direct-GPIO jumpers",
        "sensors": "MPU-6050 IMU, PCF8591 ADC (photocell, battery), light sensor connector",
        "led": "RGB status LED (common anode, active low)",
        "eeprom": "HAT ID EEPROM",
        "mechanical": "Mounting holes",
    }
)


def _uid(*parts: object) -> str:
    return str(uuid.uuid5(uuid.NAMESPACE_URL, "hat-sch/" + "/".join(map(str, parts))))


def symbol_uuid(ref: str) -> str:
    """The schematic UUID of a part's symbol (boards link footprints to it)."""
    return _uid("sym", ref)


def _snap(v: float) -> float:
    return math.ceil(v / GRID - 1e-9) * GRID


@dataclass(frozen=True)
class _Placed:
    part: Part
    x: float
    y: float


def _label_room(sym: Symbol, part: Part, side: str) -> float:
    names = [part.nets[p.number] for p in sym.side(side) if part.nets[p.number]]
    return STUB + max((len(n) for n in names), default=0) * CHAR + GRID


def _extent(sym: Symbol, part: Part) -> tuple[float, float, float, float]:
    """Left, top, right, bottom of a placed symbol around its origin (sheet axes)."""
    if sym.power_flag:
        return (-GRID, -2 * GRID, len(part.nets["1"]) * CHAR + GRID, 2 * GRID)
    hw = sym.half_width + GRID
    left = hw + (_label_room(sym, part, "L") if sym.side("L") else 0)
    right = hw + (_label_room(sym, part, "R") if sym.side("R") else 0)
    return (-left, -sym.top - 2 * GRID, right, -(sym.top - GRID * (sym.rows + 1)) + 2 * GRID)


def layout(
    circuit: Circuit,
) -> tuple[str, float, float, list[_Placed], list[tuple[str, float, float]]]:
    """Shelf-pack the symbols, a new shelf per section; the smallest paper that holds them."""
    for paper, width, height in PAPERS:
        placed: list[_Placed] = []
        titles: list[tuple[str, float, float]] = []
        x, y, shelf = MARGIN, MARGIN + GRID * 2, 0.0
        section = None
        for part in circuit.parts:
            sym = circuit.symbols[part.symbol]
            left, top, right, bottom = _extent(sym, part)
            w = right - left
            if part.section != section or x + w > width - MARGIN:
                y += shelf
                x, shelf = MARGIN, 0.0
                if part.section != section:
                    section = part.section
                    y += 2 * GRID
                    titles.append((SECTION_TITLES.get(section, section), x, y))
                    y += GRID
            ox, oy = _snap(x - left), _snap(y - top)
            placed.append(_Placed(part, ox, oy))
            x = ox + right + GRID
            shelf = max(shelf, oy + bottom - y)
        if y + shelf <= height - MARGIN:
            return paper, width, height, placed, titles
    raise ValueError("schematic: the parts do not fit on an A1 sheet")


def _font(justify: str = "", hide: bool = False, size: float = 1.27) -> SExpr:
    node: list[SExpr] = [Sym("effects"), [Sym("font"), [Sym("size"), size, size]]]
    if justify:
        node.append([Sym("justify"), *[Sym(j) for j in justify.split()]])
    if hide:
        node.append([Sym("hide"), Sym("yes")])
    return node


def _prop(name: str, value: str, x: float, y: float, hide: bool = False) -> SExpr:
    return [Sym("property"), name, value, [Sym("at"), x, y, 0], _font(hide=hide)]


def _wire(x1: float, y1: float, x2: float, y2: float, key: str) -> SExpr:
    return [
        Sym("wire"),
        [Sym("pts"), [Sym("xy"), x1, y1], [Sym("xy"), x2, y2]],
        [Sym("stroke"), [Sym("width"), 0], [Sym("type"), Sym("default")]],
        [Sym("uuid"), _uid("wire", key)],
    ]


def _label(net: str, x: float, y: float, left: bool, key: str) -> SExpr:
    return [
        Sym("label"),
        net,
        [Sym("at"), x, y, 180 if left else 0],
        _font("right bottom" if left else "left bottom"),
        [Sym("uuid"), _uid("label", key)],
    ]


def _instance(circuit: Circuit, pl: _Placed, root: str) -> list[SExpr]:
    part, sym = pl.part, circuit.symbols[pl.part.symbol]
    bom = is_bought(circuit, part)
    board = not sym.power_flag
    footprint = "" if sym.power_flag else "hat:" + circuit.footprint_of(part)
    top = -sym.top - 1.27 if not sym.power_flag else -3.81
    bottom = -(sym.top - GRID * (sym.rows + 1)) + 1.27 if not sym.power_flag else -5.08
    node: list[SExpr] = [
        Sym("symbol"),
        [Sym("lib_id"), sym.lib_id],
        [Sym("at"), pl.x, pl.y, 0],
        [Sym("unit"), 1],
        [Sym("exclude_from_sim"), Sym("no")],
        [Sym("in_bom"), Sym("yes" if bom else "no")],
        [Sym("on_board"), Sym("yes" if board else "no")],
        [Sym("dnp"), Sym("no" if part.fitted else "yes")],
        [Sym("uuid"), symbol_uuid(part.ref)],
        _prop("Reference", part.ref, pl.x, pl.y + top, hide=sym.power_flag),
        _prop("Value", part.value, pl.x, pl.y + bottom),
        _prop("Footprint", footprint, pl.x, pl.y, hide=True),
        _prop("Datasheet", "", pl.x, pl.y, hide=True),
        _prop("Description", sym.description, pl.x, pl.y, hide=True),
        _prop("Note", part.note, pl.x, pl.y, hide=True),
    ]
    node += [
        [Sym("pin"), p.number, [Sym("uuid"), _uid("pin", part.ref, p.number)]] for p in sym.pins
    ]
    node.append(
        [
            Sym("instances"),
            [
                Sym("project"),
                PROJECT,
                [Sym("path"), "/" + root, [Sym("reference"), part.ref], [Sym("unit"), 1]],
            ],
        ]
    )
    return node


def _connections(circuit: Circuit, pl: _Placed) -> list[SExpr]:
    part, sym = pl.part, circuit.symbols[pl.part.symbol]
    out: list[SExpr] = []
    if sym.power_flag:
        net = part.nets["1"]
        out.append(_wire(pl.x, pl.y, pl.x, pl.y + GRID, part.ref))
        out.append(_label(net, pl.x, pl.y + GRID, False, part.ref))
        return out
    for pin in sym.pins:
        dx, dy = sym.pin_offset(pin)
        px, py = pl.x + dx, pl.y + dy
        net = part.nets[pin.number]
        key = f"{part.ref}/{pin.number}"
        if not net:
            if pin.etype != "no_connect":
                out.append([Sym("no_connect"), [Sym("at"), px, py], [Sym("uuid"), _uid("nc", key)]])
            continue
        left = pin.side == "L"
        ex = px - STUB if left else px + STUB
        out.append(_wire(px, py, ex, py, key))
        out.append(_label(net, ex, py, left, key))
    return out


def schematic_text(circuit: Circuit, title: str, revision: str, date: str) -> str:
    """The `.kicad_sch` file of the whole circuit on one sheet."""
    root = _uid("root")
    paper, _, _, placed, titles = layout(circuit)
    used = sorted({p.symbol for p in circuit.parts})
    node: list[SExpr] = [
        Sym("kicad_sch"),
        [Sym("version"), SCHEMATIC_VERSION],
        [Sym("generator"), "eeschema"],
        [Sym("generator_version"), "9.0"],
        [Sym("uuid"), root],
        [Sym("paper"), paper],
        [
            Sym("title_block"),
            [Sym("title"), title],
            [Sym("date"), date],
            [Sym("rev"), revision],
            [Sym("comment"), 1, "Generated by hardware/hat-pcb/generate.py - edit the generator"],
        ],
        [Sym("lib_symbols"), *[symbol_sexpr(circuit.symbols[s], f"hat:{s}") for s in used]],
    ]
    for text, x, y in titles:
        node.append(
            [
                Sym("text"),
                text,
                [Sym("exclude_from_sim"), Sym("no")],
                [Sym("at"), x, y, 0],
                _font("left bottom", size=2.0),
                [Sym("uuid"), _uid("title", text)],
            ]
        )
    for pl in placed:
        node += _connections(circuit, pl)
    for pl in placed:
        node.append(_instance(circuit, pl, root))
    node.append([Sym("sheet_instances"), [Sym("path"), "/", [Sym("page"), "1"]]])
    node.append([Sym("embedded_fonts"), Sym("no")])
    return dumps(node) + "\n"
