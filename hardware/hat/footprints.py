"""The hat's footprints (pads in mm, y down) and their KiCad 9 `.kicad_mod` text."""

from __future__ import annotations

import math
import uuid
from dataclasses import dataclass

from hardware.hat.sexpr import SExpr, Sym, dumps

LIBRARY = "hat"
FOOTPRINT_VERSION = 20241229
SMD_LAYERS = ("F.Cu", "F.Mask", "F.Paste")
BARE_SMD_LAYERS = ("F.Cu", "F.Mask")
THT_LAYERS = ("*.Cu", "*.Mask")


@dataclass(frozen=True)
class Pad:
    """One pad: number, SMD or through-hole, shape, centre and size (mm), drill for holes."""

    number: str
    x: float
    y: float
    w: float
    h: float
    shape: str = "roundrect"
    drill: float = 0.0
    paste: bool = True

    @property
    def through(self) -> bool:
        """True for a plated or unplated hole."""
        return self.drill > 0

    @property
    def kind(self) -> str:
        """KiCad's pad type keyword."""
        if not self.through:
            return "smd"
        return "np_thru_hole" if self.number == "" else "thru_hole"

    @property
    def layers(self) -> tuple[str, ...]:
        """Copper and technical layers of the pad."""
        if self.through:
            return THT_LAYERS
        return SMD_LAYERS if self.paste else BARE_SMD_LAYERS


@dataclass(frozen=True)
class Line:
    """A graphic line on a layer."""

    x1: float
    y1: float
    x2: float
    y2: float
    layer: str = "F.SilkS"
    width: float = 0.12


@dataclass(frozen=True)
class Circle:
    """A graphic circle on a layer."""

    x: float
    y: float
    r: float
    layer: str = "F.SilkS"
    width: float = 0.12


@dataclass(frozen=True)
class Footprint:
    """A footprint: pads, a courtyard rectangle, silkscreen and fabrication graphics."""

    name: str
    description: str
    pads: tuple[Pad, ...]
    courtyard: tuple[float, float, float, float]
    lines: tuple[Line, ...] = ()
    circles: tuple[Circle, ...] = ()
    smd: bool = True
    bom: bool = True
    ref_at: tuple[float, float] = (0.0, 0.0)
    hide_ref: bool = False

    @property
    def lib_id(self) -> str:
        """`hat:NAME` as schematics and boards refer to it."""
        return f"{LIBRARY}:{self.name}"


def rect_lines(x1: float, y1: float, x2: float, y2: float, layer: str, width: float) -> list[Line]:
    """Four lines of a rectangle."""
    return [
        Line(x1, y1, x2, y1, layer, width),
        Line(x2, y1, x2, y2, layer, width),
        Line(x2, y2, x1, y2, layer, width),
        Line(x1, y2, x1, y1, layer, width),
    ]


def _outline(
    body: tuple[float, float, float, float], pads: list[Pad], margin: float = 0.25
) -> tuple[tuple[float, float, float, float], list[Line]]:
    """Courtyard around body and pads (rounded out to 0.05 mm) and the body on F.Fab."""
    xs = [body[0], body[2]] + [p.x - p.w / 2 for p in pads] + [p.x + p.w / 2 for p in pads]
    ys = [body[1], body[3]] + [p.y - p.h / 2 for p in pads] + [p.y + p.h / 2 for p in pads]
    court = (
        _down(min(xs) - margin),
        _down(min(ys) - margin),
        _up(max(xs) + margin),
        _up(max(ys) + margin),
    )
    return court, rect_lines(*body, "F.Fab", 0.1)


def _down(v: float) -> float:
    return round(math.floor(v / 0.05 + 1e-9) * 0.05, 2)


def _up(v: float) -> float:
    return round(math.ceil(v / 0.05 - 1e-9) * 0.05, 2)


def chip(name: str, description: str, pitch: float, pad_w: float, pad_h: float) -> Footprint:
    """A two-terminal chip part (resistor, capacitor, fuse): pads along x."""
    pads = [Pad("1", -pitch / 2, 0, pad_w, pad_h), Pad("2", pitch / 2, 0, pad_w, pad_h)]
    body = (-pitch / 2, -pad_h / 2 + 0.1, pitch / 2, pad_h / 2 - 0.1)
    court, fab = _outline(body, pads)
    return Footprint(name, description, tuple(pads), court, tuple(fab), ref_at=(0, -pad_h))


def dual_row(
    name: str, description: str, per_side: int, pitch: float, row_x: float, pad: tuple[float, float]
) -> Footprint:
    """SOIC/TSSOP: pin 1 top left, counting down the left side and up the right side."""
    top = -(per_side - 1) * pitch / 2
    pads = [Pad(str(i + 1), -row_x, top + i * pitch, pad[0], pad[1]) for i in range(per_side)]
    pads += [
        Pad(str(per_side + i + 1), row_x, -top - i * pitch, pad[0], pad[1]) for i in range(per_side)
    ]
    body_x = row_x - pad[0] / 2 - 0.1
    body = (-body_x, top - pitch / 2 - 0.3, body_x, -top + pitch / 2 + 0.3)
    court, fab = _outline(body, pads)
    mark = Line(-row_x - pad[0] / 2, top - pad[1], -row_x + pad[0] / 2, top - pad[1])
    silk = [
        Line(-body_x + 0.5, body[1] - 0.1, body_x, body[1] - 0.1),
        Line(-body_x, body[3] + 0.1, body_x, body[3] + 0.1),
        mark,
    ]
    return Footprint(
        name, description, tuple(pads), court, (*fab, *silk), ref_at=(0, body[1] - 1.2)
    )


def qfn(name: str, description: str, per_side: int, pitch: float, row: float) -> Footprint:
    """QFN without exposed pad: pin 1 top of the left side, counter-clockwise."""
    start = -(per_side - 1) * pitch / 2
    pads = []
    length, width = 0.75, 0.28
    for i in range(per_side):
        off = start + i * pitch
        pads.append(Pad(str(1 + i), -row, off, length, width))
        pads.append(Pad(str(1 + per_side + i), off, row, width, length))
        pads.append(Pad(str(1 + 2 * per_side + i), row, -off, length, width))
        pads.append(Pad(str(1 + 3 * per_side + i), -off, -row, width, length))
    half = row - 0.1
    body = (-half, -half, half, half)
    court, fab = _outline(body, pads)
    silk = [Circle(-row - 0.6, start - 0.6, 0.15, "F.SilkS", 0.3)]
    return Footprint(
        name,
        description,
        tuple(sorted(pads, key=lambda p: int(p.number))),
        court,
        tuple(fab),
        tuple(silk),
        ref_at=(0, -row - 1.5),
    )


def grid_header(
    name: str,
    description: str,
    numbers: list[list[str]],
    pitch: float = 2.54,
    drill: float = 1.0,
    size: float = 1.7,
    body: tuple[float, float, float, float] | None = None,
) -> Footprint:
    """Through-hole pins on a grid: numbers[row][col], pin '1' square, the rest round."""
    pads = []
    for r, row in enumerate(numbers):
        for c, number in enumerate(row):
            shape = "rect" if number == "1" else "circle"
            pads.append(Pad(number, c * pitch, r * pitch, size, size, shape, drill))
    cols = max(len(row) for row in numbers)
    if body is None:
        body = (-pitch / 2, -pitch / 2, (cols - 0.5) * pitch, (len(numbers) - 0.5) * pitch)
    court, fab = _outline(body, pads, margin=0.0)
    silk = rect_lines(
        body[0] - 0.12, body[1] - 0.12, body[2] + 0.12, body[3] + 0.12, "F.SilkS", 0.12
    )
    return Footprint(
        name,
        description,
        tuple(pads),
        court,
        (*fab, *silk),
        smd=False,
        ref_at=(body[0] + 1.5, body[1] - 1.0),
    )


def radial_cap(name: str, description: str, diameter: float, pitch: float) -> Footprint:
    """A radial electrolytic capacitor; pin 1 (+) square."""
    pads = (
        Pad("1", 0, 0, 1.6, 1.6, "rect", 0.8),
        Pad("2", pitch, 0, 1.6, 1.6, "circle", 0.8),
    )
    cx, r = pitch / 2, diameter / 2
    court = (round(cx - r - 0.3, 2), -r - 0.3, round(cx + r + 0.3, 2), r + 0.3)
    plus = [Line(-1.6, -2.2, -0.6, -2.2), Line(-1.1, -2.7, -1.1, -1.7)]
    return Footprint(
        name,
        description,
        pads,
        court,
        tuple(plus),
        (Circle(cx, 0, r + 0.12), Circle(cx, 0, r, "F.Fab", 0.1)),
        smd=False,
        ref_at=(cx, -r - 1.0),
    )


def _ids(name: str, *parts: object) -> str:
    return str(uuid.uuid5(uuid.NAMESPACE_URL, "hat/" + name + "/" + "/".join(map(str, parts))))


def pad_sexpr(pad: Pad, angle: float, extra: list[SExpr], owner: str) -> SExpr:
    """One `(pad ...)` node, optionally with a net, at the footprint's absolute angle."""
    at: list[SExpr] = [Sym("at"), pad.x, pad.y]
    if angle:
        at.append(angle)
    node: list[SExpr] = [
        Sym("pad"),
        pad.number,
        Sym(pad.kind),
        Sym(pad.shape),
        at,
        [Sym("size"), pad.w, pad.h],
    ]
    if pad.through:
        node.append([Sym("drill"), pad.drill])
    node.append([Sym("layers"), *pad.layers])
    if pad.shape == "roundrect":
        node.append([Sym("roundrect_rratio"), 0.25])
    node += extra
    node.append([Sym("uuid"), _ids(owner, "pad", pad.number, pad.x, pad.y)])
    return node


def _font(size: float = 1.0) -> SExpr:
    return [
        Sym("effects"),
        [Sym("font"), [Sym("size"), size, size], [Sym("thickness"), round(size * 0.15, 3)]],
    ]


def graphics(fp: Footprint, owner: str) -> list[SExpr]:
    """Lines, circles and the courtyard of a footprint."""
    nodes: list[SExpr] = []
    for i, ln in enumerate(fp.lines):
        nodes.append(
            [
                Sym("fp_line"),
                [Sym("start"), ln.x1, ln.y1],
                [Sym("end"), ln.x2, ln.y2],
                [Sym("stroke"), [Sym("width"), ln.width], [Sym("type"), Sym("solid")]],
                [Sym("layer"), ln.layer],
                [Sym("uuid"), _ids(owner, "line", i)],
            ]
        )
    for i, c in enumerate(fp.circles):
        nodes.append(
            [
                Sym("fp_circle"),
                [Sym("center"), c.x, c.y],
                [Sym("end"), c.x + c.r, c.y],
                [Sym("stroke"), [Sym("width"), c.width], [Sym("type"), Sym("solid")]],
                [Sym("fill"), Sym("no")],
                [Sym("layer"), c.layer],
                [Sym("uuid"), _ids(owner, "circle", i)],
            ]
        )
    x1, y1, x2, y2 = fp.courtyard
    nodes.append(
        [
            Sym("fp_rect"),
            [Sym("start"), x1, y1],
            [Sym("end"), x2, y2],
            [Sym("stroke"), [Sym("width"), 0.05], [Sym("type"), Sym("solid")]],
            [Sym("fill"), Sym("no")],
            [Sym("layer"), "F.CrtYd"],
            [Sym("uuid"), _ids(owner, "court")],
        ]
    )
    return nodes


def property_sexpr(
    name: str, value: str, at: tuple[float, float], layer: str, hide: bool, owner: str, angle: float
) -> SExpr:
    """A footprint `(property ...)` node."""
    node: list[SExpr] = [Sym("property"), name, value, [Sym("at"), at[0], at[1], angle]]
    node.append([Sym("layer"), layer])
    if hide:
        node.append([Sym("hide"), Sym("yes")])
    node += [[Sym("uuid"), _ids(owner, "prop", name)], _font()]
    return node


def attributes(fp: Footprint) -> SExpr:
    """The `(attr ...)` node: SMD or through-hole, excluded from BOM/positions when asked."""
    attr: list[SExpr] = [Sym("attr"), Sym("smd" if fp.smd else "through_hole")]
    if not fp.bom:
        attr += [Sym("exclude_from_pos_files"), Sym("exclude_from_bom")]
    return attr


def kicad_mod(fp: Footprint) -> str:
    """The library file text of one footprint."""
    owner = "lib/" + fp.name
    node: list[SExpr] = [
        Sym("footprint"),
        fp.name,
        [Sym("version"), FOOTPRINT_VERSION],
        [Sym("generator"), "hat_generate"],
        [Sym("generator_version"), "9.0"],
        [Sym("layer"), "F.Cu"],
        [Sym("descr"), fp.description],
        property_sexpr("Reference", "REF**", fp.ref_at, "F.SilkS", False, owner, 0),
        property_sexpr("Value", fp.name, (0, 0), "F.Fab", False, owner, 0),
        attributes(fp),
        *graphics(fp, owner),
        *[pad_sexpr(p, 0, [], owner) for p in fp.pads],
        [Sym("embedded_fonts"), Sym("no")],
    ]
    return dumps(node) + "\n"


def _pi_header() -> Footprint:
    # Seen from the top: odd pins (1, 3, ...) on the inner row, even pins on the board edge row.
    numbers = [[str(2 * c + 2) for c in range(20)], [str(2 * c + 1) for c in range(20)]]
    fp = grid_header(
        "RPi_GPIO_2x20_P2.54mm",
        "Raspberry Pi 40-pin GPIO header (female socket fitted on the bottom side)",
        numbers,
    )
    return fp


def _servo_block() -> Footprint:
    # Four 3-pin servo positions side by side: column c = servo, rows signal, V+, GND.
    numbers = [[str(3 * c + r + 1) for c in range(4)] for r in range(3)]
    pitch = 2.54
    body = (-pitch / 2 + 0.05, -pitch / 2, 3.5 * pitch - 0.05, 2.5 * pitch)
    return grid_header(
        "Servo_3x4_P2.54mm",
        "Four 3-pin servo headers (signal, V+, GND from the top), 2.54 mm",
        numbers,
        body=body,
    )


def _module() -> Footprint:
    # Input column x=0, output column x=15.24; GND on the two top rows, power on the two below.
    numbers = [["1", "5"], ["2", "6"], ["3", "7"], ["4", "8"]]
    pads = []
    for r, row in enumerate(numbers):
        for c, number in enumerate(row):
            shape = "rect" if number in ("1", "5") else "circle"
            pads.append(Pad(number, c * 15.24, r * 2.54, 1.8, 1.8, shape, 1.0))
    body = (-2.0, -2.0, 17.24, 9.62)
    court, fab = _outline(body, pads, margin=0.0)
    silk = rect_lines(
        body[0] - 0.12, body[1] - 0.12, body[2] + 0.12, body[3] + 0.12, "F.SilkS", 0.12
    )
    labels = [Line(2.0, 5.08, 4.0, 5.08), Line(11.24, 5.08, 13.24, 5.08)]
    return Footprint(
        "BuckModule_2x4_P2.54mm_15.24mm",
        "Pre-built DC-DC buck module on two 1x4 2.54 mm headers 15.24 mm apart: "
        "IN GND,GND,VIN,VIN / OUT GND,GND,VOUT,VOUT",
        tuple(pads),
        court,
        (*fab, *silk, *labels),
        smd=False,
        ref_at=(7.62, -3.0),
    )


def _jst_ph(pins: int) -> Footprint:
    pads = [
        Pad(str(i + 1), i * 2.0, 0, 1.2, 1.75, "rect" if i == 0 else "oval", 0.75)
        for i in range(pins)
    ]
    body = (-1.95, -1.7, (pins - 1) * 2.0 + 1.95, 2.8)
    court, fab = _outline(body, pads, margin=0.3)
    silk = rect_lines(
        body[0] - 0.11, body[1] - 0.11, body[2] + 0.11, body[3] + 0.11, "F.SilkS", 0.12
    )
    return Footprint(
        f"JST_PH_B{pins}B-PH-K_1x{pins:02d}_P2.00mm_Vertical",
        f"JST PH {pins}-pin vertical header, 2.00 mm",
        tuple(pads),
        court,
        (*fab, *silk),
        smd=False,
        ref_at=(body[0] + 1.0, body[1] - 1.0),
    )


def _terminal() -> Footprint:
    pads = [
        Pad("1", 0, 0, 2.6, 2.6, "rect", 1.3),
        Pad("2", 0, 5.08, 2.6, 2.6, "circle", 1.3),
    ]
    # Wire entry faces -x (the board edge); the screws are on top.
    body = (-4.6, -2.54 - 0.1, 5.2, 7.62 + 0.1)
    court, fab = _outline(body, pads, margin=0.25)
    silk = rect_lines(
        body[0] - 0.12, body[1] - 0.12, body[2] + 0.12, body[3] + 0.12, "F.SilkS", 0.12
    )
    return Footprint(
        "TerminalBlock_1x02_P5.08mm",
        "2-pole screw terminal, 5.08 mm pitch (e.g. Phoenix MKDS 1,5/2-5,08, 13.5 A)",
        tuple(pads),
        court,
        (*fab, *silk),
        smd=False,
        ref_at=(5.5, -3.5),
    )


def _jumper() -> Footprint:
    pads = (
        Pad("1", -0.65, 0, 1.0, 1.5, "rect", paste=False),
        Pad("2", 0.65, 0, 1.0, 1.5, "rect", paste=False),
    )
    body = (-1.15, -0.75, 1.15, 0.75)
    court, _ = _outline(body, list(pads), margin=0.25)
    silk = rect_lines(-1.4, -1.0, 1.4, 1.0, "F.SilkS", 0.12)
    return Footprint(
        "SolderJumper_2_Open",
        "Two-pad solder jumper, open (bridge with solder to close)",
        pads,
        court,
        tuple(silk),
        bom=False,
        ref_at=(0, -1.8),
    )


def _test_point() -> Footprint:
    pads = (Pad("1", 0, 0, 1.5, 1.5, "circle", paste=False),)
    return Footprint(
        "TestPoint_Pad_D1.5mm",
        "SMD test point pad, 1.5 mm",
        pads,
        (-1.0, -1.0, 1.0, 1.0),
        circles=(Circle(0, 0, 0.95),),
        bom=False,
        ref_at=(0, -1.8),
    )


def _mounting_hole() -> Footprint:
    pads = (Pad("", 0, 0, 2.75, 2.75, "circle", 2.75),)
    return Footprint(
        "MountingHole_2.75mm_M2.5",
        "M2.5 mounting hole (HAT specification), unplated; keep-out for the screw head",
        pads,
        (-3.0, -3.0, 3.0, 3.0),
        circles=(Circle(0, 0, 2.75, "Cmts.User", 0.1),),
        smd=False,
        bom=False,
        ref_at=(0, 0),
        hide_ref=True,
    )


def all_footprints() -> dict[str, Footprint]:
    """Every footprint of the project library, by name."""
    fps = [
        chip("R_0603_1608Metric", "Resistor 0603", 1.6, 0.8, 0.95),
        chip("C_0603_1608Metric", "Capacitor 0603", 1.6, 0.8, 0.95),
        chip("C_0805_2012Metric", "Capacitor 0805", 1.9, 1.0, 1.45),
        chip(
            "Fuse_2410_6125Metric",
            "SMD fuse 2410 (6125 metric), e.g. Littelfuse 451",
            5.2,
            1.5,
            2.8,
        ),
        dual_row("SOIC-8_3.9x4.9mm_P1.27mm", "SOIC-8 3.9 mm body", 4, 1.27, 2.575, (1.75, 0.6)),
        dual_row("SOIC-16_3.9x9.9mm_P1.27mm", "SOIC-16 3.9 mm body", 8, 1.27, 2.575, (1.75, 0.6)),
        dual_row(
            "TSSOP-28_4.4x9.7mm_P0.65mm", "TSSOP-28 4.4 mm body", 14, 0.65, 2.875, (1.45, 0.45)
        ),
        qfn(
            "QFN-24_4x4mm_P0.5mm",
            "QFN-24 4x4 mm, 0.5 mm pitch (no exposed pad copper)",
            6,
            0.5,
            2.0,
        ),
        _pi_header(),
        _servo_block(),
        _module(),
        _jst_ph(2),
        _jst_ph(4),
        _terminal(),
        _jumper(),
        _test_point(),
        _mounting_hole(),
        grid_header("PinHeader_1x02_P2.54mm", "Pin header 1x02, 2.54 mm", [["1", "2"]]),
        grid_header("PinHeader_1x04_P2.54mm", "Pin header 1x04, 2.54 mm", [["1", "2", "3", "4"]]),
        radial_cap(
            "CP_Radial_D8.0mm_P3.50mm", "Electrolytic capacitor, radial, D8 mm, 3.5 mm", 8.0, 3.5
        ),
    ]
    return {fp.name: fp for fp in fps}
