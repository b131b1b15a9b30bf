"""The body tree: parts with ids, types, parent slots, orientations, colours and parameters."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace

from genome.parts import PartType, spec


class BodyError(ValueError):
    """A body (or genome file) is not valid; names the part (and line) where it is wrong."""

    def __init__(self, message: str, part_id: str | None = None, line: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.part_id = part_id
        self.line = line

    def __str__(self) -> str:
        where = f"part {self.part_id}: " if self.part_id else ""
        return f"{where}{self.message}"


@dataclass(frozen=True)
class Part:
    """One part of a body and the subtree hanging from its child slots."""

    id: str
    type: PartType
    orientation: int = 0
    colour: str | None = None
    params: tuple[float, ...] = ()
    children: tuple[tuple[int, Part], ...] = ()

    def child(self, slot: int) -> Part | None:
        """The part attached at a child slot, if any."""
        for s, p in self.children:
            if s == slot:
                return p
        return None

    def free_slots(self) -> tuple[int, ...]:
        """Child slots with nothing attached, in slot order."""
        used = {s for s, _ in self.children}
        return tuple(s for s in spec(self.type).child_slots if s not in used)

    def with_child(self, slot: int, child: Part | None) -> Part:
        """A copy with the child at slot replaced (None removes it); children stay slot-sorted."""
        kept = [(s, p) for s, p in self.children if s != slot]
        if child is not None:
            kept.append((slot, child))
        return replace(self, children=tuple(sorted(kept, key=lambda sp: sp[0])))

    def walk(self) -> Iterator[Part]:
        """Depth-first, pre-order, children in slot order."""
        stack: list[Part] = [self]
        while stack:
            part = stack.pop()
            yield part
            stack.extend(p for _, p in reversed(part.children))

    def size(self) -> int:
        """Number of parts in this subtree."""
        return sum(1 for _ in self.walk())


# A path from the root: the sequence of slots followed.
Path = tuple[int, ...]


@dataclass(frozen=True)
class Body:
    """A robot body: a tree of parts with a core at the root."""

    root: Part
    _index: dict[str, Part] = field(default_factory=dict, compare=False, repr=False)

    def parts(self) -> Iterator[Part]:
        """All parts, depth-first from the core, children in slot order."""
        return self.root.walk()

    def __len__(self) -> int:
        return self.root.size()

    def count(self, part_type: PartType) -> int:
        """Number of parts of one type."""
        return sum(1 for p in self.parts() if p.type is part_type)

    def active_hinges(self) -> list[Part]:
        """Active hinges in depth-first order: the order of servo channels and brain outputs."""
        return [p for p in self.parts() if p.type is PartType.ACTIVE_HINGE]

    def part(self, part_id: str) -> Part:
        """The part with this id; KeyError when there is none."""
        if not self._index:
            self._index.update({p.id: p for p in self.parts()})
        return self._index[part_id]

    def paths(self) -> Iterator[tuple[Path, Part, Part | None]]:
        """Every part with its slot path from the root and its parent (None for the core)."""
        stack: list[tuple[Path, Part, Part | None]] = [((), self.root, None)]
        while stack:
            path, part, parent = stack.pop()
            yield path, part, parent
            stack.extend(((*path, s), c, part) for s, c in reversed(part.children))

    def at(self, path: Path) -> Part:
        """The part reached by following slots from the root."""
        part = self.root
        for slot in path:
            nxt = part.child(slot)
            if nxt is None:
                raise KeyError(f"no part at path {path}")
            part = nxt
        return part

    def replace_at(self, path: Path, new: Part | None) -> Body:
        """A new body with the subtree at path replaced (None removes it; not the root)."""
        if not path:
            if new is None:
                raise ValueError("cannot remove the core")
            return Body(new)
        chain = [self.root]
        for slot in path[:-1]:
            nxt = chain[-1].child(slot)
            if nxt is None:
                raise KeyError(f"no part at path {path}")
            chain.append(nxt)
        node: Part | None = new
        for parent, slot in zip(reversed(chain), reversed(path), strict=True):
            node = parent.with_child(slot, node)
        assert node is not None
        return Body(node)

    def inputs(self) -> int:
        """Sensor inputs of the whole body (the core's IMU included)."""
        return sum(spec(p.type).inputs for p in self.parts())

    def outputs(self) -> int:
        """Actuator outputs of the whole body (one per active hinge)."""
        return sum(spec(p.type).outputs for p in self.parts())
