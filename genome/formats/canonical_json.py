"""The canonical JSON genome ("tol-genome", version 1): versioned, lossless and byte-stable.

Layout: {"format": "tol-genome", "version": 1, "name", "body", "lineage"} plus optional
"brain" (any JSON object: spline points, CPPN genomes, a Revolve brain) and "robogen_brain".
A part is {"id", "type" (RoboGen long name), "orientation" (0-3), "colour" (or null),
"params" ({name: SI value}), "children" ({"<RoboGen text slot>": part})}. Output has sorted
keys, a two-space indent, floats by repr and a trailing newline, so write(read(write(g)))
is write(g) byte for byte.
"""

from __future__ import annotations

import bisect
import json
import math
import re
from collections.abc import Callable
from typing import Any

from genome.body import Body, Part
from genome.colours import normalise_colour
from genome.formats.common import MAX_NUMBER_CHARS, GenomeFileError, ParsedGenome, shown
from genome.genome import Genome, Lineage, RoboGenBrain
from genome.parts import PartType, spec

FORMAT_NAME = "tol-genome"
FORMAT_VERSION = 1
# Deeper part nesting is refused rather than risking Python's recursion limit.
MAX_DEPTH = 200
# Brain data nested deeper than this is refused (it is a sign of a recursive YAML alias).
MAX_DATA_DEPTH = 100

_TOP_KEYS = frozenset({"format", "version", "name", "body", "brain", "robogen_brain", "lineage"})
_PART_KEYS = frozenset({"id", "type", "orientation", "colour", "params", "children"})
_LINEAGE_KEYS = frozenset({"parents", "seed", "operations", "generation"})
_ROBOGEN_BRAIN_KEYS = frozenset({"hidden", "weights", "params"})
_SLOT = re.compile(r"^[0-9]+$")
# A JSON string literal (skipped) or a brace: enough to find every object's opening line.
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[{}]', re.DOTALL)


# --- pieces shared with the other formats ----------------------------------------------------


def id_problem(part_id: str) -> str | None:
    """Why a string cannot be a part id (ids are one word in every format), or None."""
    if not part_id:
        return "a part id cannot be empty"
    if any(c.isspace() for c in part_id):
        return f"part id {part_id!r} contains white space"
    return None


def check_json_data(value: object, where: str = "brain", depth: int = 0) -> None:
    """Raise ValueError unless value is plain JSON data (finite numbers, string keys)."""
    if depth > MAX_DATA_DEPTH:
        raise ValueError(f"{where}: nested deeper than {MAX_DATA_DEPTH} levels")
    if value is None or isinstance(value, str | bool | int):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{where}: {value} is not a finite number")
        return
    if isinstance(value, list):
        for i, item in enumerate(value):
            check_json_data(item, f"{where}[{i}]", depth + 1)
        return
    if isinstance(value, dict):
        for key, item in value.items():
            if not isinstance(key, str):
                raise ValueError(f"{where}: key {key!r} is not a string")
            check_json_data(item, f"{where}.{key}", depth + 1)
        return
    raise ValueError(f"{where}: {type(value).__name__} value {value!r} is not JSON data")


def lineage_to_data(lineage: Lineage) -> dict[str, Any]:
    """A lineage as plain JSON data."""
    return {
        "parents": list(lineage.parents),
        "seed": lineage.seed,
        "operations": list(lineage.operations),
        "generation": lineage.generation,
    }


def lineage_from_data(data: object) -> Lineage:
    """A lineage from plain JSON data; ValueError says what is wrong."""
    if not isinstance(data, dict):
        raise ValueError("lineage must be an object")
    _no_unknown_keys(data, _LINEAGE_KEYS, "lineage")
    parents = data.get("parents", [])
    operations = data.get("operations", [])
    seed = data.get("seed")
    generation = data.get("generation", 0)
    if not _is_str_list(parents):
        raise ValueError("lineage.parents must be a list of strings")
    if not _is_str_list(operations):
        raise ValueError("lineage.operations must be a list of strings")
    if seed is not None and not _is_int(seed):
        raise ValueError("lineage.seed must be an integer or null")
    if not _is_int(generation) or generation < 0:
        raise ValueError("lineage.generation must be a non-negative integer")
    return Lineage(tuple(parents), seed, tuple(operations), generation)


def robogen_brain_to_data(brain: RoboGenBrain) -> dict[str, Any]:
    """The RoboGen brain section as plain JSON data."""
    return {
        "hidden": [[part, kind] for part, kind in brain.hidden],
        "weights": [[s, si, d, di, float(w)] for s, si, d, di, w in brain.weights],
        "params": [
            [part, io, kind, [float(v) for v in values]] for part, io, kind, values in brain.params
        ],
    }


def robogen_brain_from_data(data: object) -> RoboGenBrain:
    """The RoboGen brain section from plain JSON data; ValueError says what is wrong."""
    if not isinstance(data, dict):
        raise ValueError("robogen_brain must be an object")
    _no_unknown_keys(data, _ROBOGEN_BRAIN_KEYS, "robogen_brain")
    hidden = data.get("hidden", [])
    weights = data.get("weights", [])
    params = data.get("params", [])
    for name, rows in (("hidden", hidden), ("weights", weights), ("params", params)):
        if not isinstance(rows, list):
            raise ValueError(f"robogen_brain.{name} must be a list")
    typed_hidden: list[tuple[str, str]] = []
    for i, h in enumerate(hidden):
        if not (_is_str_list(h) and len(h) == 2):
            raise ValueError(f"robogen_brain.hidden[{i}] must be [part, neuron type]")
        typed_hidden.append((h[0], h[1]))
    typed_weights: list[tuple[str, int, str, int, float]] = []
    for i, w in enumerate(weights):
        ok = (
            isinstance(w, list)
            and len(w) == 5
            and isinstance(w[0], str)
            and _is_int(w[1])
            and isinstance(w[2], str)
            and _is_int(w[3])
            and _is_number(w[4])
        )
        if not ok:
            raise ValueError(f"robogen_brain.weights[{i}] must be [source, io, target, io, weight]")
        typed_weights.append((w[0], w[1], w[2], w[3], float(w[4])))
    typed_params: list[tuple[str, int, str | None, tuple[float, ...]]] = []
    for i, p in enumerate(params):
        ok = (
            isinstance(p, list)
            and len(p) == 4
            and isinstance(p[0], str)
            and _is_int(p[1])
            and (p[2] is None or isinstance(p[2], str))
            and isinstance(p[3], list)
            and all(_is_number(v) for v in p[3])
        )
        if not ok:
            raise ValueError(
                f"robogen_brain.params[{i}] must be [part, io, neuron type or null, [values]]"
            )
        typed_params.append((p[0], p[1], p[2], tuple(float(v) for v in p[3])))
    return RoboGenBrain(tuple(typed_hidden), tuple(typed_weights), tuple(typed_params))


def _no_unknown_keys(data: dict[Any, Any], known: frozenset[str], where: str) -> None:
    unknown = sorted(str(k) for k in data if k not in known)
    if unknown:
        names = ", ".join(repr(k) for k in unknown)
        raise ValueError(f"unknown key{'s' if len(unknown) > 1 else ''} in {where}: {names}")


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: object) -> bool:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    return math.isfinite(value)


def _is_str_list(value: object) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) for v in value)


# --- writing ---------------------------------------------------------------------------------


def _part_to_data(part: Part) -> dict[str, Any]:
    names = [p.name for p in spec(part.type).params]
    if len(names) != len(part.params):
        raise ValueError(
            f"part {part.id}: {part.type.value} takes {len(names)} parameters, "
            f"got {len(part.params)}"
        )
    return {
        "id": part.id,
        "type": part.type.value,
        "orientation": part.orientation,
        "colour": part.colour,
        "params": {n: float(v) for n, v in zip(names, part.params, strict=True)},
        "children": {str(s): _part_to_data(c) for s, c in part.children},
    }


def write_json(genome: Genome) -> str:
    """The canonical JSON text of a genome; ValueError if its brain is not JSON data."""
    data: dict[str, Any] = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "name": genome.name,
        "body": _part_to_data(genome.body.root),
        "lineage": lineage_to_data(genome.lineage),
    }
    if genome.brain is not None:
        check_json_data(genome.brain)
        data["brain"] = genome.brain
    if genome.robogen_brain is not None:
        data["robogen_brain"] = robogen_brain_to_data(genome.robogen_brain)
    return json.dumps(data, sort_keys=True, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


# --- reading ---------------------------------------------------------------------------------


class _Object(dict[str, Any]):
    """A decoded JSON object that remembers the line of its opening brace."""

    line: int = 1


def _object_lines(text: str) -> list[int]:
    """Line of each object's opening brace, in the order the objects close (= decode order)."""
    newlines = [i for i, c in enumerate(text) if c == "\n"]
    opened: list[int] = []
    lines: list[int] = []
    for m in _TOKEN.finditer(text):
        token = m.group()
        if token == "{":
            opened.append(m.start())
        elif token == "}" and opened:
            lines.append(bisect.bisect_left(newlines, opened.pop()) + 1)
    return lines


def _pairs_hook(text: str, source: str) -> Callable[[list[tuple[str, Any]]], _Object]:
    lines = iter(_object_lines(text))

    def hook(pairs: list[tuple[str, Any]]) -> _Object:
        obj = _Object()
        obj.line = next(lines, 1)
        for key, value in pairs:
            if key in obj:
                raise GenomeFileError(source, obj.line, f"duplicate key {key!r}")
            obj[key] = value
        return obj

    return hook


def _plain(value: Any) -> Any:
    """Decoded JSON data with every line-remembering object turned back into a dict."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


class _Reader:
    """One parse: the source name and the line of every part seen so far."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.line_of: dict[str, int] = {}

    def error(self, line: int, message: str) -> GenomeFileError:
        return GenomeFileError(self.source, max(line, 1), message)

    def genome(self, data: object) -> Genome:
        if not isinstance(data, _Object):
            raise self.error(1, f"a {FORMAT_NAME} file must hold one JSON object")
        line = data.line
        if data.get("format") != FORMAT_NAME:
            raise self.error(line, f'not a {FORMAT_NAME} file (needs "format": "{FORMAT_NAME}")')
        version = data.get("version")
        if version != FORMAT_VERSION or not _is_int(version):
            raise self.error(
                line, f"unsupported {FORMAT_NAME} version {version!r} (this reader knows 1)"
            )
        try:
            _no_unknown_keys(data, _TOP_KEYS, "the genome")
        except ValueError as e:
            raise self.error(line, str(e)) from None
        name = data.get("name")
        if name is not None and not isinstance(name, str):
            raise self.error(line, "name must be a string or null")
        if "body" not in data:
            raise self.error(line, "no body")
        root = self.part(data["body"], line, 0)
        brain = data.get("brain")
        if brain is not None:
            if not isinstance(brain, dict):
                raise self.error(line, "brain must be an object or null")
            self.checked(check_json_data, brain, brain)
            brain = _plain(brain)
        robogen = data.get("robogen_brain")
        robogen_brain = None
        if robogen is not None:
            robogen_brain = self.checked(robogen_brain_from_data, robogen, robogen)
        lineage = Lineage()
        if "lineage" in data:
            lineage = self.checked(lineage_from_data, data["lineage"], data["lineage"])
        return Genome(Body(root), name, brain, robogen_brain, lineage)

    def checked(self, fn: Callable[[Any], Any], value: object, near: object) -> Any:
        """fn(value), with a ValueError turned into a file error at near's line."""
        try:
            return fn(value)
        except ValueError as e:
            raise self.error(getattr(near, "line", 1), str(e)) from None

    def part(self, data: object, parent_line: int, depth: int) -> Part:
        if not isinstance(data, _Object):
            raise self.error(parent_line, "a part must be a JSON object")
        line = data.line
        if depth > MAX_DEPTH:
            raise self.error(line, f"body nested deeper than {MAX_DEPTH} parts")
        try:
            _no_unknown_keys(data, _PART_KEYS, "part")
        except ValueError as e:
            raise self.error(line, str(e)) from None
        part_id = data.get("id")
        if not isinstance(part_id, str):
            raise self.error(line, "a part needs an id (a string)")
        problem = id_problem(part_id)
        if problem:
            raise self.error(line, problem)
        if part_id in self.line_of:
            raise self.error(
                line, f"duplicate part id {part_id!r} (first on line {self.line_of[part_id]})"
            )
        self.line_of[part_id] = line
        type_name = data.get("type")
        try:
            part_type = PartType(type_name)
        except ValueError:
            known = ", ".join(t.value for t in PartType)
            raise self.error(
                line, f"part {part_id}: unknown part type {type_name!r} (one of {known})"
            ) from None
        orientation = data.get("orientation", 0)
        if not _is_int(orientation) or orientation not in (0, 1, 2, 3):
            raise self.error(line, f"part {part_id}: orientation {orientation!r} not in 0-3")
        colour = data.get("colour")
        if colour is not None:
            if not isinstance(colour, str):
                raise self.error(line, f"part {part_id}: colour must be a string or null")
            try:
                colour = normalise_colour(colour)
            except ValueError as e:
                raise self.error(line, f"part {part_id}: {e}") from None
        params = self.params(data.get("params", {}), part_id, part_type, line)
        children = data.get("children", {})
        if not isinstance(children, dict):
            raise self.error(line, f"part {part_id}: children must be an object")
        slots = spec(part_type).child_slots
        kids: list[tuple[int, Part]] = []
        for key, child in children.items():
            child_line = getattr(child, "line", line)
            if not _SLOT.match(key) or int(key) not in slots:
                raise self.error(
                    child_line,
                    f"part {part_id}: {part_type.value} has no slot {key!r} "
                    f"(slots: {', '.join(map(str, slots)) or 'none'})",
                )
            kids.append((int(key), self.part(child, line, depth + 1)))
        kids.sort(key=lambda sc: sc[0])
        return Part(part_id, part_type, orientation, colour, params, tuple(kids))

    def params(
        self, data: object, part_id: str, part_type: PartType, line: int
    ) -> tuple[float, ...]:
        specs = spec(part_type).params
        names = [p.name for p in specs]
        if not isinstance(data, dict):
            raise self.error(line, f"part {part_id}: params must be an object")
        if set(data) != set(names):
            want = ", ".join(names) if names else "none"
            got = ", ".join(sorted(data)) or "none"
            raise self.error(
                line, f"part {part_id}: {part_type.value} params are {want}, got {got}"
            )
        values: list[float] = []
        for name in names:
            value = data[name]
            if not _is_number(value):
                raise self.error(line, f"part {part_id}: param {name} must be a finite number")
            values.append(float(value))
        return tuple(values)


class _LongNumberError(ValueError):
    """A JSON number longer than MAX_NUMBER_CHARS (raised before it is converted)."""

    def __init__(self, token: str) -> None:
        super().__init__(token)
        self.token = token


def _number_parser(convert: Callable[[str], Any]) -> Callable[[str], Any]:
    def parse(token: str) -> Any:
        if len(token) > MAX_NUMBER_CHARS:
            raise _LongNumberError(token)
        return convert(token)

    return parse


def parse_json(text: str, source: str = "<string>") -> ParsedGenome:
    """Read a canonical JSON genome; every problem is a GenomeFileError at FILE:LINE."""
    try:
        data = json.loads(
            text,
            object_pairs_hook=_pairs_hook(text, source),
            parse_int=_number_parser(int),
            parse_float=_number_parser(float),
        )
    except _LongNumberError as e:
        line = text.count("\n", 0, max(text.find(e.token), 0)) + 1
        raise GenomeFileError(source, line, f"{shown(e.token)} is too long for a number") from None
    except json.JSONDecodeError as e:
        raise GenomeFileError(source, e.lineno, f"not valid JSON: {e.msg}") from None
    except RecursionError:
        raise GenomeFileError(source, 1, "JSON nested too deeply") from None
    reader = _Reader(source)
    genome = reader.genome(data)
    return ParsedGenome(genome, source, dict(reader.line_of))
