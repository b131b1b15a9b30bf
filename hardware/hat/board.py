"""The KiCad 9 board: placed footprints, routed tracks, GND pours, hole keep-outs, outline."""

from __future__ import annotations

import itertools
import math
import uuid
from dataclasses import dataclass
from types import MappingProxyType

from hardware.hat.circuit import GND, V3V3, V5, VBAT, VSERVO, Circuit
from hardware.hat.copper import (
    BOTTOM,
    TOP,
    Keepout,
    NetRoute,
    PadShape,
    Result,
    Rules,
    Track,
)
from hardware.hat.footprints import (
    Footprint,
    Pad,
    all_footprints,
    attributes,
    graphics,
    pad_sexpr,
    property_sexpr,
)
from hardware.hat.placement import (
    BOARD_H,
    BOARD_W,
    BOTTOM_SIDE,
    CORNER_R,
    HOLE_KEEPOUT_R,
    HOLES,
    PLACEMENT,
    PREROUTES,
    SERVO_PITCH,
    SERVO_X0,
)
from hardware.hat.router import Router
from hardware.hat.schematic import PROJECT, symbol_uuid
from hardware.hat.sexpr import SExpr, Sym, dumps
from hardware.hat.stitching import stitch

BOARD_VERSION = 20241229
ORIGIN = (100.0, 60.0)
SIGNAL = 0.2
TAP = 0.2
STITCH_PITCH = 2.5
ROUTE_SEED = 2
NET_WIDTHS = MappingProxyType(
    {
        "VBAT_IN": 1.5,
        "VBAT_FUSED": 1.5,
        "VBAT_PROT": 1.5,
        VBAT: 1.5,
        VSERVO: 1.5,
        V5: 1.0,
        GND: 0.4,
        V3V3: 0.3,
    }
)
POWER_ORDER = ("VBAT_IN", "VBAT_FUSED", "VBAT_PROT", VSERVO, VBAT, V5)
LAYER_NAMES = {TOP: "F.Cu", BOTTOM: "B.Cu"}


def _uid(*parts: object) -> str:
    return str(uuid.uuid5(uuid.NAMESPACE_URL, "hat-pcb/" + "/".join(map(str, parts))))


def rotate(x: float, y: float, angle: float) -> tuple[float, float]:
    """A footprint-local offset turned by KiCad's angle (counter-clockwise on screen, y down)."""
    c, s = round(math.cos(math.radians(angle)), 12), round(math.sin(math.radians(angle)), 12)
    return x * c + y * s, -x * s + y * c


@dataclass(frozen=True)
class PlacedPad:
    """A pad of a placed part, with its net and board-local copper."""

    ref: str
    pad: Pad
    net: str
    shape: PadShape


def placed_pads(circuit: Circuit) -> list[PlacedPad]:
    """Every pad of every part on the board, in board-local millimetres."""
    fps = all_footprints()
    out = []
    for part in circuit.parts:
        if circuit.symbols[part.symbol].power_flag:
            continue
        if part.ref not in PLACEMENT:
            raise ValueError(f"board: no placement for {part.ref}")
        x0, y0, rot = PLACEMENT[part.ref]
        fp = fps[circuit.footprint_of(part)]
        for pad in fp.pads:
            dx, dy = rotate(pad.x, pad.y, rot)
            w, h = (pad.h, pad.w) if rot % 180 else (pad.w, pad.h)
            net = part.nets.get(pad.number, "") if pad.number else ""
            if pad.number and not net:
                pin = circuit.symbols[part.symbol].pin(pad.number).name
                net = f"unconnected-({part.ref}-{pin}-Pad{pad.number})"
            side = BOTTOM if part.ref in BOTTOM_SIDE else TOP
            layers = (TOP, BOTTOM) if pad.through else (side,)
            shape = PadShape(net, x0 + dx, y0 + dy, w, h, pad.shape, layers, pad.drill)
            out.append(PlacedPad(part.ref, pad, net, shape))
    return out


def prerouted() -> tuple[Track, ...]:
    """The hand-placed tracks of PREROUTES."""
    return tuple(
        Track(net, layer, a[0], a[1], b[0], b[1], TAP)
        for net, layer, pts in PREROUTES
        for a, b in itertools.pairwise(pts)
    )


def net_routes(pads: list[PlacedPad]) -> list[NetRoute]:
    """What to route: power first (wide, small pads as thin taps), then signals, 3V3 and GND.

    A pad where a pre-route starts is left out: the pre-route joins it to another pad."""
    starts = {(net, pts[0]) for net, _, pts in PREROUTES}
    by_net: dict[str, list[int]] = {}
    for i, p in enumerate(pads):
        if (p.net, (round(p.shape.x, 4), round(p.shape.y, 4))) in starts:
            continue
        if p.net:
            by_net.setdefault(p.net, []).append(i)
    routes = []
    for net, idx in by_net.items():
        if len(idx) < 2:
            continue
        width = NET_WIDTHS.get(net, SIGNAL)
        main = tuple(i for i in idx if min(pads[i].shape.w, pads[i].shape.h) >= width - 1e-9)
        taps = tuple(i for i in idx if i not in main)
        if not main:
            main, taps = (taps[0],), taps[1:]
        routes.append(NetRoute(net, width, main, taps, TAP, pour=net == GND))

    def key(r: NetRoute) -> tuple[int, float, str]:
        if r.net in POWER_ORDER:
            return (0, POWER_ORDER.index(r.net), r.net)
        if r.net in (V3V3, GND):
            return (2, 0 if r.net == V3V3 else 1, r.net)
        xs = [pads[i].shape.x for i in r.pads + r.taps]
        ys = [pads[i].shape.y for i in r.pads + r.taps]
        return (1, max(xs) - min(xs) + max(ys) - min(ys), r.net)

    return sorted(routes, key=key)


def route_board(circuit: Circuit, attempts: int = 10) -> tuple[list[PlacedPad], Result]:
    """Place the parts and route every net."""
    pads = placed_pads(circuit)
    keepouts = [Keepout(x, y, HOLE_KEEPOUT_R) for x, y in HOLES]
    routes = net_routes(pads)
    widths = sorted({r.width for r in routes} | {TAP})
    router = Router(
        BOARD_W, BOARD_H, [p.shape for p in pads], keepouts, widths, Rules(), CORNER_R, prerouted()
    )
    fixed = sum(1 for r in routes if r.net in POWER_ORDER)
    result = router.route(routes, attempts, fixed, seed=ROUTE_SEED)
    return pads, stitch(router, result, GND, STITCH_PITCH)


def _xy(x: float, y: float) -> list[SExpr]:
    return [Sym("xy"), round(ORIGIN[0] + x, 4), round(ORIGIN[1] + y, 4)]


def _outline() -> list[SExpr]:
    r, w, h = CORNER_R, BOARD_W, BOARD_H
    lines = [((r, 0), (w - r, 0)), ((w, r), (w, h - r)), ((w - r, h), (r, h)), ((0, h - r), (0, r))]
    arcs = [
        ((0, r), (r, 0), (r, r)),
        ((w - r, 0), (w, r), (w - r, r)),
        ((w, h - r), (w - r, h), (w - r, h - r)),
        ((r, h), (0, h - r), (r, h - r)),
    ]
    nodes: list[SExpr] = []
    stroke: SExpr = [Sym("stroke"), [Sym("width"), 0.1], [Sym("type"), Sym("default")]]
    for k, (a, b) in enumerate(lines):
        nodes.append(
            [
                Sym("gr_line"),
                [Sym("start"), *_xy(*a)[1:]],
                [Sym("end"), *_xy(*b)[1:]],
                stroke,
                [Sym("layer"), "Edge.Cuts"],
                [Sym("uuid"), _uid("edge", k)],
            ]
        )
    for k, (a, b, c) in enumerate(arcs):
        mid_angle = math.atan2((a[1] + b[1]) / 2 - c[1], (a[0] + b[0]) / 2 - c[0])
        mid = (c[0] + r * math.cos(mid_angle), c[1] + r * math.sin(mid_angle))
        nodes.append(
            [
                Sym("gr_arc"),
                [Sym("start"), *_xy(*a)[1:]],
                [Sym("mid"), *_xy(*mid)[1:]],
                [Sym("end"), *_xy(*b)[1:]],
                stroke,
                [Sym("layer"), "Edge.Cuts"],
                [Sym("uuid"), _uid("arc", k)],
            ]
        )
    return nodes


def _zone(net: int, name: str, layer: str, pts: list[tuple[float, float]], key: str) -> SExpr:
    return [
        Sym("zone"),
        [Sym("net"), net],
        [Sym("net_name"), kicad_net(name)],
        [Sym("layer"), layer],
        [Sym("uuid"), _uid("zone", key)],
        [Sym("hatch"), Sym("edge"), 0.5],
        [Sym("connect_pads"), Sym("yes"), [Sym("clearance"), 0.25]],
        [Sym("min_thickness"), 0.25],
        [Sym("filled_areas_thickness"), Sym("no")],
        [
            Sym("fill"),
            Sym("yes"),
            [Sym("thermal_gap"), 0.5],
            [Sym("thermal_bridge_width"), 0.5],
            [Sym("island_removal_mode"), 0],
        ],
        [Sym("polygon"), [Sym("pts"), *[_xy(x, y) for x, y in pts]]],
    ]


def _keepout(x: float, y: float, r: float, key: str) -> SExpr:
    pts = [
        (x + r * math.cos(2 * math.pi * k / 24), y + r * math.sin(2 * math.pi * k / 24))
        for k in range(24)
    ]
    return [
        Sym("zone"),
        [Sym("net"), 0],
        [Sym("net_name"), ""],
        [Sym("layers"), "F.Cu", "B.Cu"],
        [Sym("uuid"), _uid("keepout", key)],
        [Sym("name"), "screw head keep-out"],
        [Sym("hatch"), Sym("edge"), 0.5],
        [Sym("connect_pads"), [Sym("clearance"), 0]],
        [Sym("min_thickness"), 0.25],
        [Sym("filled_areas_thickness"), Sym("no")],
        [
            Sym("keepout"),
            [Sym("tracks"), Sym("not_allowed")],
            [Sym("vias"), Sym("not_allowed")],
            [Sym("pads"), Sym("allowed")],
            [Sym("copperpour"), Sym("not_allowed")],
            [Sym("footprints"), Sym("allowed")],
        ],
        [Sym("fill"), [Sym("thermal_gap"), 0.5], [Sym("thermal_bridge_width"), 0.5]],
        [Sym("polygon"), [Sym("pts"), *[_xy(px, py) for px, py in pts]]],
    ]


def _text(text: str, x: float, y: float, size: float, key: str) -> SExpr:
    return [
        Sym("gr_text"),
        text,
        [Sym("at"), round(ORIGIN[0] + x, 4), round(ORIGIN[1] + y, 4), 0],
        [Sym("layer"), "F.SilkS"],
        [Sym("uuid"), _uid("text", key)],
        [
            Sym("effects"),
            [Sym("font"), [Sym("size"), size, size], [Sym("thickness"), round(size * 0.15, 3)]],
        ],
    ]


def _flipped(node: SExpr) -> SExpr:
    """A footprint node moved to the bottom side: F.* layers become B.*, texts mirrored."""
    if isinstance(node, list):
        out = [_flipped(item) for item in node]
        if out and out[0] == "effects":
            out.append([Sym("justify"), Sym("mirror")])
        return out
    if isinstance(node, str) and not isinstance(node, Sym) and node.startswith("F."):
        return "B." + node[2:]
    return node


def _footprint(
    circuit: Circuit,
    ref: str,
    fp: Footprint,
    nets: dict[str, int],
    by_pad: dict[tuple[str, str], str],
) -> SExpr:
    node = _top_footprint(circuit, ref, fp, nets, by_pad)
    return _flipped(node) if ref in BOTTOM_SIDE else node


def _top_footprint(
    circuit: Circuit,
    ref: str,
    fp: Footprint,
    nets: dict[str, int],
    by_pad: dict[tuple[str, str], str],
) -> SExpr:
    part = circuit.part(ref)
    x, y, rot = PLACEMENT[ref]
    owner = "board/" + ref
    pads = []
    for pad in fp.pads:
        name = by_pad.get((ref, pad.number), "") if pad.number else ""
        extra: list[SExpr] = [[Sym("net"), nets[name], kicad_net(name)]] if name else []
        pads.append(pad_sexpr(pad, rot, extra, owner))
    return [
        Sym("footprint"),
        fp.lib_id,
        [Sym("layer"), "F.Cu"],
        [Sym("uuid"), _uid("fp", ref)],
        [Sym("at"), round(ORIGIN[0] + x, 4), round(ORIGIN[1] + y, 4), rot]
        if rot
        else [Sym("at"), round(ORIGIN[0] + x, 4), round(ORIGIN[1] + y, 4)],
        [Sym("descr"), fp.description],
        property_sexpr("Reference", ref, fp.ref_at, "F.SilkS", fp.hide_ref, owner, rot),
        property_sexpr("Value", part.value, (0, 0), "F.Fab", True, owner, rot),
        property_sexpr("Footprint", fp.lib_id, (0, 0), "F.Fab", True, owner, rot),
        property_sexpr("Datasheet", "", (0, 0), "F.Fab", True, owner, rot),
        property_sexpr("Description", fp.description, (0, 0), "F.Fab", True, owner, rot),
        [Sym("path"), "/" + symbol_uuid(ref)],
        [Sym("sheetname"), "/"],
        [Sym("sheetfile"), f"{PROJECT}.kicad_sch"],
        attributes(fp),
        *graphics(fp, owner),
        *pads,
        [Sym("embedded_fonts"), Sym("no")],
    ]


def kicad_net(name: str) -> str:
    """The board's name of a net: labels on the root sheet are '/NAME' in KiCad."""
    return name if name.startswith("unconnected-(") else "/" + name


def board_text(circuit: Circuit, pads: list[PlacedPad], result: Result) -> str:
    """The `.kicad_pcb` file."""
    names = sorted({p.net for p in pads if p.net})
    nets = {name: i + 1 for i, name in enumerate(names)}
    by_pad = {(p.ref, p.pad.number): p.net for p in pads}
    fps = all_footprints()
    node: list[SExpr] = [
        Sym("kicad_pcb"),
        [Sym("version"), BOARD_VERSION],
        [Sym("generator"), "pcbnew"],
        [Sym("generator_version"), "9.0"],
        [Sym("general"), [Sym("thickness"), 1.6], [Sym("legacy_teardrops"), Sym("no")]],
        [Sym("paper"), "A4"],
        [Sym("title_block"), [Sym("title"), "Triangle of Life robot hat"], [Sym("rev"), "1.0"]],
        _layers(),
        [
            Sym("setup"),
            [Sym("pad_to_mask_clearance"), 0],
            [Sym("allow_soldermask_bridges_in_footprints"), Sym("no")],
            [Sym("tenting"), Sym("front"), Sym("back")],
        ],
        [Sym("net"), 0, ""],
    ]
    node += [[Sym("net"), i, kicad_net(name)] for name, i in nets.items()]
    for part in circuit.parts:
        if circuit.symbols[part.symbol].power_flag:
            continue
        node.append(_footprint(circuit, part.ref, fps[circuit.footprint_of(part)], nets, by_pad))
    node += _outline()
    node.append(_text("TRIANGLE OF LIFE ROBOT HAT v1.0", 48.0, 20.9, 0.8, "title"))
    node.append(_text("+BATT-", 1.6, 27.0, 0.8, "batt"))
    for ch in range(16):
        node.append(_text(str(ch), SERVO_X0 + SERVO_PITCH * ch, 55.3, 0.8, f"ch{ch}"))
    for k, t in enumerate(result.tracks):
        node.append(
            [
                Sym("segment"),
                [Sym("start"), round(ORIGIN[0] + t.x1, 4), round(ORIGIN[1] + t.y1, 4)],
                [Sym("end"), round(ORIGIN[0] + t.x2, 4), round(ORIGIN[1] + t.y2, 4)],
                [Sym("width"), t.width],
                [Sym("layer"), LAYER_NAMES[t.layer]],
                [Sym("net"), nets[t.net]],
                [Sym("uuid"), _uid("seg", k)],
            ]
        )
    for k, v in enumerate(result.vias):
        node.append(
            [
                Sym("via"),
                [Sym("at"), round(ORIGIN[0] + v.x, 4), round(ORIGIN[1] + v.y, 4)],
                [Sym("size"), v.size],
                [Sym("drill"), v.drill],
                [Sym("layers"), "F.Cu", "B.Cu"],
                [Sym("net"), nets[v.net]],
                [Sym("uuid"), _uid("via", k)],
            ]
        )
    outline = [(0.0, 0.0), (BOARD_W, 0.0), (BOARD_W, BOARD_H), (0.0, BOARD_H)]
    for layer in ("F.Cu", "B.Cu"):
        node.append(_zone(nets[GND], GND, layer, outline, layer))
    for k, (x, y) in enumerate(HOLES):
        node.append(_keepout(x, y, HOLE_KEEPOUT_R, str(k)))
    node.append([Sym("embedded_fonts"), Sym("no")])
    return dumps(node) + "\n"


def _layers() -> SExpr:
    rows: list[tuple[int, str, str, str]] = [
        (0, "F.Cu", "signal", ""),
        (2, "B.Cu", "signal", ""),
        (9, "F.Adhes", "user", "F.Adhesive"),
        (11, "B.Adhes", "user", "B.Adhesive"),
        (13, "F.Paste", "user", ""),
        (15, "B.Paste", "user", ""),
        (5, "F.SilkS", "user", "F.Silkscreen"),
        (7, "B.SilkS", "user", "B.Silkscreen"),
        (1, "F.Mask", "user", ""),
        (3, "B.Mask", "user", ""),
        (17, "Dwgs.User", "user", "User.Drawings"),
        (19, "Cmts.User", "user", "User.Comments"),
        (21, "Eco1.User", "user", "User.Eco1"),
        (23, "Eco2.User", "user", "User.Eco2"),
        (25, "Edge.Cuts", "user", ""),
        (27, "Margin", "user", ""),
        (31, "F.CrtYd", "user", "F.Courtyard"),
        (29, "B.CrtYd", "user", "B.Courtyard"),
        (35, "F.Fab", "user", ""),
        (33, "B.Fab", "user", ""),
    ]
    node: list[SExpr] = [Sym("layers")]
    for number, name, kind, user in rows:
        item: list[SExpr] = [number, name, Sym(kind)]
        if user:
            item.append(user)
        node.append(item)
    return node
