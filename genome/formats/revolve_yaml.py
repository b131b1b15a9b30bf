"""Revolve YAML genomes (as in ci-group/revolve experiments/examples/yaml): read and write.

Revolve numbering differs from ours (RoboGen text slots) and is mapped here, in one place:
- core children keyed 0 front (-y), 1 back (+y), 2 right (+x), 3 left (-x) = our 2, 3, 1, 0;
- a brick's children keyed 1 (opposite the parent), 2 (right), 3 (left) = our 0, 2, 1;
- a hinge's (or bar joint's) child keyed 1 = our 0; key 0 of a non-core part is the face
  toward the parent, so it is an error.
A child's own `slot` is the face it turns toward its parent; only 0 is buildable here, any
other value is an error (Revolve itself ignores the key). `orientation` is in degrees, any
multiple of 90 (-90 is 270); `params` may hold red/green/blue in 0..1 and, for a
ParametricJoint, length (m), tilt and rotation (degrees; missing ones take the catalogue
defaults). The top-level `brain:` mapping is kept as Genome.brain["revolve"]; what Revolve
has no place for (any other brain data, a RoboGen brain, the lineage) goes in a top-level
`tol:` mapping in the canonical JSON layout, which Revolve's loader ignores.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any, TypeVar

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode

from genome.body import Body, Part
from genome.colours import colour_from_rgb, colour_rgb
from genome.formats.canonical_json import (
    MAX_DEPTH,
    check_json_data,
    id_problem,
    lineage_from_data,
    lineage_to_data,
    robogen_brain_from_data,
    robogen_brain_to_data,
)
from genome.formats.common import MAX_NUMBER_CHARS, GenomeFileError, ParsedGenome, shown
from genome.genome import Genome, Lineage
from genome.parts import PartType, default_params, spec

_T = TypeVar("_T")


class _GenomeLoader(yaml.SafeLoader):
    """PyYAML's safe loader without aliases (a few KB of nested aliases expand to billions of
    nodes) and without numbers too long to convert."""

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()  # type: ignore[no-untyped-call]
            raise yaml.composer.ComposerError(
                None,
                None,
                f"aliases (*{event.anchor}) are not allowed in a genome",
                event.start_mark,
            )
        node: Node | None = super().compose_node(parent, index)
        return node

    def construct_yaml_int(self, node: ScalarNode) -> int:
        if len(node.value) > MAX_NUMBER_CHARS:
            raise yaml.constructor.ConstructorError(
                None, None, f"{shown(node.value)} is too long for a number", node.start_mark
            )
        value: int = super().construct_yaml_int(node)
        return value


_GenomeLoader.add_constructor("tag:yaml.org,2002:int", _GenomeLoader.construct_yaml_int)


class _GenomeDumper(yaml.SafeDumper):
    """PyYAML's safe dumper writing shared objects out in full (the loader refuses aliases)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


_REVOLVE_TYPES: dict[str, PartType] = {
    "Core": PartType.CORE,
    "CoreComponent": PartType.CORE,
    "FixedBrick": PartType.FIXED_BRICK,
    "ActiveHinge": PartType.ACTIVE_HINGE,
    "PassiveHinge": PartType.PASSIVE_HINGE,
    "ParametricJoint": PartType.PARAMETRIC_JOINT,
    "TouchSensor": PartType.TOUCH_SENSOR,
    "LightSensor": PartType.LIGHT_SENSOR,
}

# Revolve child key -> our (RoboGen text) slot, per part type.
_JOINT_SLOTS = {1: 0}
_SLOTS_FROM_REVOLVE: dict[PartType, dict[int, int]] = {
    PartType.CORE: {0: 2, 1: 3, 2: 1, 3: 0},
    PartType.FIXED_BRICK: {1: 0, 2: 2, 3: 1},
    PartType.ACTIVE_HINGE: _JOINT_SLOTS,
    PartType.PASSIVE_HINGE: _JOINT_SLOTS,
    PartType.PARAMETRIC_JOINT: _JOINT_SLOTS,
    PartType.TOUCH_SENSOR: {},
    PartType.LIGHT_SENSOR: {},
}

# Revolve's core gives all four faces a vertical tangent; ours (RoboGen's) gives the left
# and right faces a horizontal one, a quarter turn away (+1 on the left, -1 on the right, about
# the outward normal). Children on those faces shift their orientation by this much on reading.
_CORE_ORIENTATION_SHIFT = {0: -1, 1: 1}

_TOP_KEYS = ("id", "body", "brain", "tol")
_PART_KEYS = ("id", "type", "orientation", "params", "children", "slot")
_TOL_KEYS = ("brain", "robogen_brain", "lineage")
_COLOUR_KEYS = ("red", "green", "blue")
# Angles in the file are degrees, written rounded so that writing is stable after a read.
_DEGREE_DECIMALS = 9
_COLOUR_DECIMALS = 4


def _revolve_name(part_type: PartType) -> str:
    return "Core" if part_type is PartType.CORE else part_type.value


class _Reader:
    """One parse: the YAML loader (for scalar values), the source and the part lines."""

    def __init__(self, text: str, source: str) -> None:
        self.text = text
        self.source = source
        self.line_of: dict[str, int] = {}
        self.loader: _GenomeLoader | None = None

    def error(self, node: Node | None, message: str) -> GenomeFileError:
        line = node.start_mark.line + 1 if node is not None else 1
        return GenomeFileError(self.source, line, message)

    def compose(self) -> Node:
        try:
            self.loader = _GenomeLoader(self.text)
            try:
                root = self.loader.get_single_node()
            finally:
                self.loader.dispose()
        except yaml.MarkedYAMLError as e:
            raise self.yaml_error(e) from None
        except yaml.reader.ReaderError as e:
            line = self.text.count("\n", 0, e.position) + 1
            raise GenomeFileError(self.source, line, f"not YAML text: {e.reason}") from None
        except yaml.YAMLError as e:
            raise GenomeFileError(self.source, 1, f"not valid YAML: {e}") from None
        except RecursionError:
            raise GenomeFileError(self.source, 1, "YAML nested too deeply") from None
        if root is None:
            raise GenomeFileError(self.source, 1, "empty file: no body")
        return root

    def yaml_error(self, e: yaml.MarkedYAMLError) -> GenomeFileError:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark is not None else 1
        what = ", ".join(str(p) for p in (e.context, e.problem) if p) or "malformed"
        return GenomeFileError(self.source, line, f"not valid YAML: {what}")

    def value(self, node: Node) -> Any:
        """The Python value of a node (safe types only)."""
        assert self.loader is not None
        try:
            return self.loader.construct_object(node, deep=True)
        except yaml.MarkedYAMLError as e:
            raise self.yaml_error(e) from None
        except RecursionError:
            raise self.error(node, "YAML nested too deeply") from None

    def mapping(self, node: Node, what: str, keys: tuple[str, ...] | None) -> dict[Any, Node]:
        """A mapping node's value nodes by key; duplicate keys, and unknown ones when keys
        is given, are errors at the key's line."""
        if not isinstance(node, MappingNode):
            raise self.error(node, f"{what} must be a mapping")
        entries: dict[Any, Node] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, ScalarNode):
                raise self.error(key_node, f"{what}: keys must be plain words or numbers")
            key = self.value(key_node)
            if key in entries:
                raise self.error(key_node, f"{what}: duplicate key {key!r}")
            if keys is not None and key not in keys:
                raise self.error(
                    key_node, f"{what}: unknown key {key!r} (known: {', '.join(keys)})"
                )
            entries[key] = value_node
        return entries

    def word(self, node: Node, what: str) -> str:
        """A scalar taken as written (so ids like 007 or no stay strings)."""
        if not isinstance(node, ScalarNode):
            raise self.error(node, f"{what} must be a single word")
        return str(node.value)

    def number(self, node: Node, what: str) -> float:
        value = self.value(node)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(node, f"{what} must be a number, not {value!r}")
        if not math.isfinite(value):
            raise self.error(node, f"{what} must be finite")
        return float(value)

    def genome(self) -> ParsedGenome:
        root = self.compose()
        top = self.mapping(root, "the genome", _TOP_KEYS)
        if "body" not in top:
            raise self.error(root, "no body")
        name = self.word(top["id"], "id") if "id" in top else None
        body = Body(self.part(top["body"], 0))
        brain: dict[str, Any] = {}
        robogen_brain = None
        lineage = Lineage()
        if "tol" in top:
            tol = self.mapping(top["tol"], "tol", _TOL_KEYS)
            if "brain" in tol:
                brain = self.data(tol["brain"], "tol.brain")
            if "robogen_brain" in tol:
                robogen_brain = self.converted(robogen_brain_from_data, tol["robogen_brain"])
            if "lineage" in tol:
                lineage = self.converted(lineage_from_data, tol["lineage"])
        if "brain" in top:
            if "revolve" in brain:
                raise self.error(top["brain"], "brain given twice (here and in tol.brain)")
            brain["revolve"] = self.data(top["brain"], "brain")
        genome = Genome(body, name, brain or None, robogen_brain, lineage)
        return ParsedGenome(genome, self.source, dict(self.line_of))

    def data(self, node: Node, what: str) -> dict[str, Any]:
        """A mapping of plain JSON data."""
        value = self.value(node)
        if not isinstance(value, dict):
            raise self.error(node, f"{what} must be a mapping")
        try:
            check_json_data(value, what)
        except ValueError as e:
            raise self.error(node, str(e)) from None
        return value

    def converted(self, convert: Callable[[Any], _T], node: Node) -> _T:
        value = self.value(node)
        try:
            return convert(value)
        except ValueError as e:
            raise self.error(node, f"tol: {e}") from None

    def part(self, node: Node, depth: int) -> Part:
        if depth > MAX_DEPTH:
            raise self.error(node, f"body nested deeper than {MAX_DEPTH} parts")
        entries = self.mapping(node, "a part", _PART_KEYS)
        if "id" not in entries:
            raise self.error(node, "a part needs an id")
        part_id = self.word(entries["id"], "id")
        problem = id_problem(part_id)
        if problem:
            raise self.error(entries["id"], problem)
        if part_id in self.line_of:
            raise self.error(
                entries["id"],
                f"duplicate part id {part_id!r} (first on line {self.line_of[part_id]})",
            )
        # A part's line is the line of its id.
        self.line_of[part_id] = entries["id"].start_mark.line + 1
        if "type" not in entries:
            raise self.error(node, f"part {part_id}: no type")
        type_name = self.word(entries["type"], "type")
        if type_name not in _REVOLVE_TYPES:
            known = ", ".join(_REVOLVE_TYPES)
            raise self.error(
                entries["type"], f"part {part_id}: unknown part type {type_name!r} ({known})"
            )
        part_type = _REVOLVE_TYPES[type_name]
        if "slot" in entries:
            slot = self.value(entries["slot"])
            if slot != 0 or isinstance(slot, bool):
                raise self.error(
                    entries["slot"],
                    f"part {part_id}: slot {slot!r} unsupported (only 0, the face "
                    "toward the parent)",
                )
        orientation = 0
        if "orientation" in entries:
            orientation = self.orientation(entries["orientation"], part_id)
        colour, params = self.params(entries.get("params"), part_id, part_type)
        children: list[tuple[int, Part]] = []
        if "children" in entries and not _is_null(entries["children"]):
            kids = self.mapping(entries["children"], f"children of {part_id}", None)
            slots = _SLOTS_FROM_REVOLVE[part_type]
            for key, child_node in kids.items():
                slot = _revolve_slot(key)
                if slot not in slots:
                    raise self.error(child_node, _bad_slot(part_id, part_type, key))
                child = self.part(child_node, depth + 1)
                if part_type is PartType.CORE and slots[slot] in _CORE_ORIENTATION_SHIFT:
                    turned = (child.orientation + _CORE_ORIENTATION_SHIFT[slots[slot]]) % 4
                    child = replace(child, orientation=turned)
                children.append((slots[slot], child))
        children.sort(key=lambda sc: sc[0])
        return Part(part_id, part_type, orientation, colour, params, tuple(children))

    def orientation(self, node: Node, part_id: str) -> int:
        degrees = self.number(node, f"part {part_id}: orientation")
        if not degrees.is_integer() or int(degrees) % 90:
            raise self.error(
                node, f"part {part_id}: orientation {degrees:g} is not a multiple of 90 degrees"
            )
        return (int(degrees) // 90) % 4

    def params(
        self, node: Node | None, part_id: str, part_type: PartType
    ) -> tuple[str | None, tuple[float, ...]]:
        specs = spec(part_type).params
        values = list(default_params(part_type))
        if node is None or _is_null(node):
            return None, tuple(values)
        names = _COLOUR_KEYS + tuple(p.name for p in specs)
        entries = self.mapping(node, f"params of {part_id}", names)
        rgb = [k for k in _COLOUR_KEYS if k in entries]
        colour = None
        if rgb:
            if len(rgb) != 3:
                raise self.error(node, f"part {part_id}: a colour needs red, green and blue")
            channels = []
            for k in _COLOUR_KEYS:
                v = self.number(entries[k], f"part {part_id}: {k}")
                if not 0.0 <= v <= 1.0:
                    raise self.error(entries[k], f"part {part_id}: {k} {v:g} outside 0..1")
                channels.append(round(v * 255))
            colour = colour_from_rgb((channels[0], channels[1], channels[2]))
        for i, p in enumerate(specs):
            if p.name in entries:
                v = self.number(entries[p.name], f"part {part_id}: {p.name}")
                values[i] = math.radians(v) if p.unit == "rad" else v
        return colour, tuple(values)


def _is_null(node: Node) -> bool:
    return isinstance(node, ScalarNode) and node.tag == "tag:yaml.org,2002:null"


def _revolve_slot(key: object) -> int | None:
    if isinstance(key, bool):
        return None
    if isinstance(key, int):
        return key
    if isinstance(key, str) and key.isascii() and key.isdigit() and len(key) < 10:
        return int(key)
    return None


def _bad_slot(part_id: str, part_type: PartType, key: object) -> str:
    slots = _SLOTS_FROM_REVOLVE[part_type]
    known = ", ".join(map(str, slots)) or "none"
    face = " (0 is the face toward its parent)" if 0 not in slots and key == 0 else ""
    return (
        f"part {part_id}: {_revolve_name(part_type)} has no Revolve slot {key!r}{face}; "
        f"its child slots are {known}"
    )


def parse_revolve_yaml(text: str, source: str = "<string>") -> ParsedGenome:
    """Read a Revolve YAML genome; every problem is a GenomeFileError at FILE:LINE."""
    return _Reader(text, source).genome()


def _part_doc(part: Part, shift: int = 0) -> dict[str, Any]:
    doc: dict[str, Any] = {
        "id": part.id,
        "type": _revolve_name(part.type),
        "orientation": ((part.orientation - shift) % 4) * 90,
    }
    params: dict[str, float] = {}
    if part.colour is not None:
        for k, c in zip(_COLOUR_KEYS, colour_rgb(part.colour), strict=True):
            params[k] = round(c / 255, _COLOUR_DECIMALS)
    specs = spec(part.type).params
    if len(specs) != len(part.params):
        raise ValueError(
            f"part {part.id}: {part.type.value} takes {len(specs)} parameters, "
            f"got {len(part.params)}"
        )
    for p, v in zip(specs, part.params, strict=True):
        params[p.name] = round(math.degrees(v), _DEGREE_DECIMALS) if p.unit == "rad" else v
    if params:
        doc["params"] = params
    to_revolve = {ours: theirs for theirs, ours in _SLOTS_FROM_REVOLVE[part.type].items()}
    children: dict[int, Any] = {}
    for slot, child in part.children:
        if slot not in to_revolve:
            raise ValueError(f"part {part.id}: {part.type.value} has no slot {slot}")
        shift = _CORE_ORIENTATION_SHIFT.get(slot, 0) if part.type is PartType.CORE else 0
        children[to_revolve[slot]] = _part_doc(child, shift)
    if children:
        doc["children"] = dict(sorted(children.items()))
    return doc


def write_revolve_yaml(genome: Genome) -> str:
    """The Revolve YAML text of a genome (our extras under `tol:`); ValueError if unwritable."""
    doc: dict[str, Any] = {}
    if genome.name is not None:
        doc["id"] = genome.name
    doc["body"] = _part_doc(genome.body.root)
    brain = dict(genome.brain or {})
    revolve_brain = brain.pop("revolve", None)
    if revolve_brain is not None:
        if not isinstance(revolve_brain, dict):
            raise ValueError("brain['revolve'] must be a mapping")
        check_json_data(revolve_brain, "brain.revolve")
        doc["brain"] = revolve_brain
    tol: dict[str, Any] = {}
    if brain:
        check_json_data(brain)
        tol["brain"] = brain
    if genome.robogen_brain is not None:
        tol["robogen_brain"] = robogen_brain_to_data(genome.robogen_brain)
    if genome.lineage != Lineage():
        tol["lineage"] = lineage_to_data(genome.lineage)
    if tol:
        doc["tol"] = tol
    # ASCII output with escapes: PyYAML's unicode mode writes NEL/LS/PS inside quoted scalars
    # as line breaks, which read back as spaces.
    text: str = yaml.dump(
        doc,
        Dumper=_GenomeDumper,
        sort_keys=False,
        default_flow_style=False,
        allow_unicode=False,
        explicit_start=True,
    )
    return text
