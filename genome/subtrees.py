"""Subtrees of a body as the variation operators see them: where each hangs, what it counts
toward the limits, fresh part ids, and copies of subtrees under new ids."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import NamedTuple

from genome.body import Body, Part, Path
from genome.parts import PartType, spec
from genome.validation import Limits


class Tally(NamedTuple):
    """What a body or subtree counts toward the limits of Table 3.1 (a tuple, so a row of
    them is an array for vectorised checks)."""

    parts: int = 0
    inputs: int = 0
    outputs: int = 0
    servos: int = 0
    hidden: int = 0

    def plus(self, other: Tally) -> Tally:
        """Field-wise sum."""
        return Tally(*(x + y for x, y in zip(self, other, strict=True)))

    def minus(self, other: Tally) -> Tally:
        """Field-wise difference."""
        return Tally(*(x - y for x, y in zip(self, other, strict=True)))

    def within(self, limits: Limits) -> bool:
        """Whether these counts keep every limit (geometry is checked elsewhere)."""
        return self.parts >= limits.min_parts and self.under_caps(limits)

    def under_caps(self, limits: Limits) -> bool:
        """Whether these counts keep every upper limit (room to grow is not asked)."""
        return (
            self.parts <= limits.max_parts
            and self.inputs <= limits.max_inputs
            and self.outputs <= limits.max_outputs
            and self.servos <= limits.servo_channels
            and self.hidden <= limits.max_hidden
        )


# Parts, inputs, outputs and servos of one part of each type.
_COUNTS: dict[PartType, tuple[int, int, int, int]] = {
    t: (1, spec(t).inputs, spec(t).outputs, 1 if t is PartType.ACTIVE_HINGE else 0)
    for t in PartType
}


def part_tally(part_type: PartType, hidden: int = 0) -> Tally:
    """The counts of one part carrying `hidden` hidden neurons."""
    return Tally(*_COUNTS[part_type], hidden)


class Subtree(NamedTuple):
    """A part of a body with everything below it, its slot path and its counts."""

    path: Path
    part: Part
    tally: Tally


_PLACEHOLDER = Subtree((), Part("", PartType.CORE), Tally())


def subtrees(body: Body, hidden_per_part: Mapping[str, int] | None = None) -> list[Subtree]:
    """Every subtree of the body, depth-first from the core (the whole body comes first)."""
    hidden = hidden_per_part or {}
    out: list[Subtree] = []

    def visit(path: Path, part: Part) -> Tally:
        index = len(out)
        out.append(_PLACEHOLDER)
        n, i, o, s = _COUNTS[part.type]
        h = hidden.get(part.id, 0) if hidden else 0
        for slot, child in part.children:
            t = visit((*path, slot), child)
            n, i, o, s, h = n + t[0], i + t[1], o + t[2], s + t[3], h + t[4]
        tally = Tally(n, i, o, s, h)
        out[index] = Subtree(path, part, tally)
        return tally

    visit((), body.root)
    return out


def related(a: Path, b: Path) -> bool:
    """Whether one path is an ancestor of (or equal to) the other."""
    n = min(len(a), len(b))
    return a[:n] == b[:n]


def free_slots(body: Body) -> list[tuple[Path, int]]:
    """Every empty child slot: the path of its part and the slot, depth-first, slot order."""
    return [(path, slot) for path, part, _ in body.paths() for slot in part.free_slots()]


def subtree_ids(part: Part) -> list[str]:
    """The ids of a subtree, depth-first."""
    return [p.id for p in part.walk()]


class IdAllocator:
    """Hands out part ids nobody in the body uses yet: the type letter and the next number
    after the highest one in use for that letter (F7 after F6), as in the thesis listings."""

    def __init__(self, used: Iterable[str]) -> None:
        self._used: set[str] = set()
        self._next: dict[str, int] = {}
        for part_id in used:
            self._mark(part_id)

    def _mark(self, part_id: str) -> None:
        self._used.add(part_id)
        letter, digits = part_id[:1], part_id[1:]
        if digits.isascii() and digits.isdigit() and len(digits) < 10:
            self._next[letter] = max(self._next.get(letter, 0), int(digits) + 1)

    def claim(self, part_id: str) -> bool:
        """Take part_id if it is free; False when it is already in use."""
        if part_id in self._used:
            return False
        self._mark(part_id)
        return True

    def fresh(self, part_type: PartType) -> str:
        """A new id for a part of this type."""
        letter = spec(part_type).code
        number = self._next.get(letter, 0)
        while f"{letter}{number}" in self._used:
            number += 1
        part_id = f"{letter}{number}"
        self._mark(part_id)
        return part_id


def relabel(part: Part, ids: IdAllocator, keep_free: bool) -> tuple[Part, dict[str, str]]:
    """A copy of the subtree with ids unique in the body ids belongs to, and the old -> new map.

    keep_free keeps an id that is still free (parts moving from another parent); otherwise
    every part gets a fresh id (duplicates). Colours, orientations and parameters are kept.
    """
    mapping: dict[str, str] = {}
    if keep_free:
        # Claim free ids first so a renamed part never takes an id kept further down.
        for old in subtree_ids(part):
            if ids.claim(old):
                mapping[old] = old

    def copy(p: Part) -> Part:
        new_id = mapping.get(p.id)
        if new_id is None:
            new_id = ids.fresh(p.type)
            mapping[p.id] = new_id
        children = tuple((s, copy(c)) for s, c in p.children)
        return Part(new_id, p.type, p.orientation, p.colour, p.params, children)

    return copy(part), mapping


def recolour_root(body: Body, colour: str | None) -> Body:
    """The body with the core's colour replaced (None keeps it)."""
    root = body.root
    if colour is None or root.colour == colour:
        return body
    return Body(Part(root.id, root.type, root.orientation, colour, root.params, root.children))
