"""RoboGen robot text files: one line per part with depth by leading tabs, an optional colour
word, and after a blank line an optional brain section (hidden neurons, weights, neuron params).

Part line: ``<parent slot> <PartType> <id> <orientation 0-3> [COLOUR] [params...]``. Part
types are long names or RoboGen's one-letter codes; slots are RoboGen text numbering (what
``Part.children`` uses). Reading is tolerant where the meaning is clear: CRLF or CR line ends,
trailing blanks, several blanks between fields, and the colour word either right after the
orientation (thesis listings) or after the parameters (an older file in the wild). Reading is
strict where a guess could build the wrong robot: indentation must be tabs (a space in the
indentation is an error), a part that takes parameters must have all of them (no defaults),
a part that takes none must have none. Parameters in the file are in metres and DEGREES;
inside (``Part.params``) angles are radians. Parameter ranges, limits and self-intersection
are left to ``genome.validation`` (use ``ParsedGenome.line_of`` to point at the line).

Brain lines (RoboGen's three groups; here recognised by their shape, in any order, blank
lines ignored): hidden neuron ``<part id> <neuron type>``; weight ``<source part> <io id>
<target part> <io id> <weight>``; neuron parameters ``<part> <io id> <bias>`` or ``<part>
<io id> <neuron type> <value>...`` (an oscillator: period, phase, gain). A body part named
like a neuron type makes a five-field line ambiguous; it reads as a weight.

Writing is canonical: tabs, long names, ``slot Type id orientation COLOUR params`` (colour
omitted when None), children in slot order, angles in degrees rounded to 6 decimals (so
write(read(write(g))) == write(g) byte for byte), shortest exact decimals for everything
else, the brain in RoboGen's layout (body, blank, hidden, blank, weights, blank, params),
'\\n' line ends and a trailing newline. An empty brain is not written (it reads back as None);
``Genome.brain`` (JSON brain genomes) and ``Genome.name`` are not part of this format.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from genome.body import Body, Part
from genome.colours import normalise_colour
from genome.formats.common import MAX_NUMBER_CHARS, GenomeFileError, ParsedGenome, shown
from genome.genome import Genome, RoboGenBrain
from genome.parts import UNSUPPORTED_ROBOGEN, PartType, part_type_from_name, spec

# Degrees are written with this many decimals, so that reading re-derives the same radians.
ANGLE_DECIMALS = 6

# RoboGen's neuron type words (case-insensitive in RoboGen) and how they are written.
NEURON_TYPES: dict[str, str] = {
    "simple": "Simple",
    "sigmoid": "Sigmoid",
    "logistic": "Sigmoid",
    "ctrnn_sigmoid": "CTRNN_Sigmoid",
    "oscillator": "Oscillator",
}

_INT = re.compile(r"[0-9]{1,9}")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


@dataclass
class _Node:
    """A part while the tree is being read (mutable; becomes a Part at the end)."""

    id: str
    type: PartType
    orientation: int
    colour: str | None
    params: tuple[float, ...]
    line: int
    children: dict[int, int] = field(default_factory=dict)  # slot -> node index


def _error(source: str, line: int, message: str) -> GenomeFileError:
    return GenomeFileError(source, line, message)


def _lines(text: str) -> list[str]:
    """Lines without line ends (CRLF, CR or LF) and without trailing blanks."""
    text = text.removeprefix("\ufeff").replace("\r\n", "\n").replace("\r", "\n")
    return [line.rstrip() for line in text.split("\n")]


def _is_number(token: str) -> bool:
    return bool(_NUMBER.fullmatch(token) or _NON_FINITE.fullmatch(token))


def _number(token: str, what: str, source: str, line: int) -> float:
    """A finite decimal number, or a GenomeFileError naming the field."""
    if len(token) > MAX_NUMBER_CHARS:
        raise _error(source, line, f"{what} {shown(token)} is too long for a number")
    if _NON_FINITE.fullmatch(token):
        raise _error(source, line, f"{what} {token!r} is not a finite number")
    if not _NUMBER.fullmatch(token):
        raise _error(source, line, f"{what} {token!r} is not a number")
    value = float(token)
    if not math.isfinite(value):
        raise _error(source, line, f"{what} {token!r} is not a finite number")
    return value


def _integer(token: str, what: str, source: str, line: int) -> int:
    if not _INT.fullmatch(token):
        raise _error(source, line, f"{what} {shown(token)} is not a whole number below 10^9")
    return int(token)


def _is_part_type(token: str) -> bool:
    """Whether a token names a RoboGen part type (built here or not)."""
    if token in UNSUPPORTED_ROBOGEN or token in UNSUPPORTED_ROBOGEN.values():
        return True
    try:
        part_type_from_name(token)
    except KeyError:
        return False
    return True


def _colour(token: str, source: str, line: int) -> str:
    if token[0] in "0123456789+-.":
        raise _error(source, line, f"{token!r} is not a number")
    try:
        return normalise_colour(token)
    except ValueError as exc:
        raise _error(source, line, str(exc)) from None


def _params_from_file(
    part_type: PartType, values: list[float], source: str, line: int
) -> tuple[float, ...]:
    """File parameters (metres, degrees) to SI (metres, radians); all must be given."""
    specs = spec(part_type).params
    if len(values) != len(specs):
        if not specs:
            raise _error(source, line, f"{part_type.value} takes no parameters, got {len(values)}")
        wanted = ", ".join(f"{p.name} ({'deg' if p.unit == 'rad' else p.unit})" for p in specs)
        raise _error(
            source,
            line,
            f"{part_type.value} takes {len(specs)} parameters ({wanted}), got {len(values)}",
        )
    return tuple(
        math.radians(v) if p.unit == "rad" else v for v, p in zip(values, specs, strict=True)
    )


def _part_line(
    raw: str, number: int, source: str
) -> tuple[int, int, PartType, str, int, str | None, tuple[float, ...]]:
    """Depth, slot, type, id, orientation, colour and SI params of one part line."""
    depth = len(raw) - len(raw.lstrip("\t"))
    rest = raw[depth:]
    if rest[:1].isspace():
        raise _error(source, number, "indentation must be tabs only (found a space)")
    tokens = rest.split()
    if len(tokens) < 4:
        raise _error(
            source,
            number,
            f"expected '<slot> <PartType> <id> <orientation 0-3> [COLOUR] [params]', got {rest!r}",
        )
    slot = _integer(tokens[0], "slot", source, number)
    try:
        part_type = part_type_from_name(tokens[1])
    except KeyError as exc:
        name = UNSUPPORTED_ROBOGEN.get(tokens[1], tokens[1])
        if name in UNSUPPORTED_ROBOGEN.values():
            supported = ", ".join(t.value for t in PartType)
            message = f"RoboGen part type {name} is not built here (supported: {supported})"
        else:
            message = str(exc.args[0])
        raise _error(source, number, message) from None
    part_id = tokens[2]
    if not _INT.fullmatch(tokens[3]) or int(tokens[3]) > 3:
        raise _error(source, number, f"orientation {shown(tokens[3])} is not 0, 1, 2 or 3")
    orientation = int(tokens[3])
    extra = tokens[4:]
    colour: str | None = None
    if extra and not _is_number(extra[0]):
        colour = _colour(extra.pop(0), source, number)
    if extra and not _is_number(extra[-1]):
        if colour is not None:
            raise _error(source, number, f"a second colour word {extra[-1]!r}")
        colour = _colour(extra.pop(), source, number)
    values = [_number(t, f"{part_type.value} parameter", source, number) for t in extra]
    params = _params_from_file(part_type, values, source, number)
    return depth, slot, part_type, part_id, orientation, colour, params


def _read_body(lines: list[str], start: int, source: str) -> tuple[list[_Node], int]:
    """Nodes of the body (index 0 = root) from lines[start:], and the index after the body."""
    nodes: list[_Node] = []
    stack: list[int] = []  # node index at each depth of the current path
    line_of_id: dict[str, int] = {}
    i = start
    while i < len(lines) and lines[i]:
        number = i + 1
        depth, slot, part_type, part_id, orientation, colour, params = _part_line(
            lines[i], number, source
        )
        if not nodes:
            if depth:
                raise _error(source, number, "missing root: the first part line is indented")
            if slot != 0:
                raise _error(source, number, f"the root line's slot must be 0, got {slot}")
            if part_type is not PartType.CORE:
                raise _error(
                    source, number, f"the root must be a CoreComponent, not {part_type.value}"
                )
        elif depth == 0:
            raise _error(source, number, "a second root (a part line without indentation)")
        elif depth > len(stack):
            raise _error(
                source,
                number,
                f"indentation jumps from {len(stack) - 1} to {depth} tabs (one more at most)",
            )
        elif part_type is PartType.CORE:
            raise _error(source, number, "a CoreComponent can only be the root")
        if part_id in line_of_id:
            raise _error(
                source,
                number,
                f"duplicate part id {part_id!r} (first on line {line_of_id[part_id]})",
            )
        if nodes:
            del stack[depth:]
            parent = nodes[stack[-1]]
            slots = spec(parent.type).child_slots
            if slot not in slots:
                listed = ", ".join(map(str, slots)) or "none"
                raise _error(
                    source,
                    number,
                    f"{parent.type.value} {parent.id} has no slot {slot} (slots: {listed})",
                )
            if slot in parent.children:
                other = nodes[parent.children[slot]]
                raise _error(
                    source,
                    number,
                    f"slot {slot} of {parent.id} is taken by {other.id} (line {other.line})",
                )
            parent.children[slot] = len(nodes)
        line_of_id[part_id] = number
        stack.append(len(nodes))
        nodes.append(_Node(part_id, part_type, orientation, colour, params, number))
        i += 1
    return nodes, i


def _build(nodes: list[_Node]) -> Part:
    """Immutable parts from the nodes, leaves first (children always follow their parent)."""
    built: dict[int, Part] = {}
    for index in reversed(range(len(nodes))):
        n = nodes[index]
        children = tuple((s, built.pop(c)) for s, c in sorted(n.children.items()))
        built[index] = Part(n.id, n.type, n.orientation, n.colour, n.params, children)
    return built[0]


def _read_brain(
    lines: list[str], start: int, part_ids: set[str], source: str
) -> RoboGenBrain | None:
    """The brain section after the body, or None when there is none."""
    hidden: list[tuple[str, str]] = []
    weights: list[tuple[str, int, str, int, float]] = []
    params: list[tuple[str, int, str | None, tuple[float, ...]]] = []

    def known(part_id: str, number: int) -> str:
        if part_id not in part_ids:
            raise _error(source, number, f"no body part {part_id!r}")
        return part_id

    for i in range(start, len(lines)):
        raw, number = lines[i], i + 1
        tokens = raw.split()
        if not tokens:
            continue
        if len(tokens) >= 4 and _INT.fullmatch(tokens[0]) and _is_part_type(tokens[1]):
            raise _error(
                source,
                number,
                "a part line after the blank line that ends the body (remove the blank line)",
            )
        if raw[:1].isspace():
            raise _error(source, number, "brain lines are not indented")
        is_weight = len(tokens) == 5 and bool(
            _INT.fullmatch(tokens[1]) and _INT.fullmatch(tokens[3])
        )
        if len(tokens) == 2:
            kind = NEURON_TYPES.get(tokens[1].lower())
            if kind is None:
                raise _error(source, number, f"unknown neuron type {tokens[1]!r}")
            hidden.append((known(tokens[0], number), kind))
        elif len(tokens) == 3:
            io = _integer(tokens[1], "io id", source, number)
            bias = _number(tokens[2], "bias", source, number)
            params.append((known(tokens[0], number), io, None, (bias,)))
        elif len(tokens) >= 4 and tokens[2].lower() in NEURON_TYPES and tokens[2] not in part_ids:
            io = _integer(tokens[1], "io id", source, number)
            values = tuple(_number(t, "neuron parameter", source, number) for t in tokens[3:])
            kind = NEURON_TYPES[tokens[2].lower()]
            params.append((known(tokens[0], number), io, kind, values))
        elif is_weight:
            src, dst = known(tokens[0], number), known(tokens[2], number)
            w = _number(tokens[4], "weight", source, number)
            weights.append((src, int(tokens[1]), dst, int(tokens[3]), w))
        else:
            raise _error(
                source,
                number,
                "not a brain line: expected '<part> <type>', '<part> <io> <part> <io> <weight>',"
                " '<part> <io> <bias>' or '<part> <io> <type> <params...>'",
            )
    if not (hidden or weights or params):
        return None
    return RoboGenBrain(tuple(hidden), tuple(weights), tuple(params))


def parse_robogen(text: str, source: str = "<string>") -> ParsedGenome:
    """Read a RoboGen robot text file; malformed input raises GenomeFileError(source, line)."""
    lines = _lines(text)
    start = 0
    while start < len(lines) and not lines[start]:
        start += 1
    if start == len(lines):
        raise _error(source, 1, "empty file: expected a CoreComponent root line")
    nodes, end = _read_body(lines, start, source)
    ids = {n.id for n in nodes}
    brain = _read_brain(lines, end, ids, source)
    genome = Genome(Body(_build(nodes)), robogen_brain=brain)
    return ParsedGenome(genome, source, {n.id: n.line for n in nodes})


def format_number(value: float) -> str:
    """Shortest decimal that reads back as exactly this float, without an exponent."""
    return str(np.format_float_positional(value + 0.0, trim="-"))


def _params_to_file(part: Part) -> list[str]:
    specs = spec(part.type).params
    if len(part.params) != len(specs):
        raise ValueError(
            f"part {part.id}: {part.type.value} takes {len(specs)} parameters, "
            f"has {len(part.params)}"
        )
    out: list[str] = []
    for value, p in zip(part.params, specs, strict=True):
        if not math.isfinite(value):
            raise ValueError(f"part {part.id}: {p.name} {value} is not finite")
        if p.unit == "rad":
            out.append(format_number(round(math.degrees(value), ANGLE_DECIMALS)))
        else:
            out.append(format_number(value))
    return out


def _part_text(slot: int, part: Part) -> str:
    if not part.id or any(c.isspace() for c in part.id):
        raise ValueError(f"part id {part.id!r} cannot be written (empty or with blanks)")
    if part.orientation not in (0, 1, 2, 3):
        raise ValueError(f"part {part.id}: orientation {part.orientation} not in 0-3")
    fields = [str(slot), part.type.value, part.id, str(part.orientation)]
    if part.colour is not None:
        fields.append(normalise_colour(part.colour))
    return " ".join(fields + _params_to_file(part))


def _brain_text(brain: RoboGenBrain) -> list[str]:
    hidden = [f"{part} {kind}" for part, kind in brain.hidden]
    weights = [
        f"{src} {src_io} {dst} {dst_io} {format_number(w)}"
        for src, src_io, dst, dst_io, w in brain.weights
    ]
    params = []
    for part, io, kind, values in brain.params:
        head = f"{part} {io}" if kind is None else f"{part} {io} {kind}"
        params.append(" ".join([head, *(format_number(v) for v in values)]))
    return ["", *hidden, "", *weights, "", *params]


def write_robogen(genome: Genome) -> str:
    """The canonical RoboGen text of a genome's body and RoboGen brain."""
    out: list[str] = []
    stack: list[tuple[int, int, Part]] = [(0, 0, genome.body.root)]
    while stack:
        depth, slot, part = stack.pop()
        out.append("\t" * depth + _part_text(slot, part))
        children = sorted(part.children, key=lambda sc: sc[0], reverse=True)
        stack.extend((depth + 1, s, c) for s, c in children)
    brain = genome.robogen_brain
    if brain is not None and (brain.hidden or brain.weights or brain.params):
        out.extend(_brain_text(brain))
    return "\n".join(out) + "\n"
