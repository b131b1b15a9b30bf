"""Tree edit distance between two bodies (thesis §3.6 and ch. 10 Appendix B).

The thesis used Zhang-Shasha; we compute the same optimal distance with APTED (the apted
package), which is faster on bushy 30-part bodies (zss's worst pairs took over 20 ms).

Every part is a node labelled (part type, slot in its parent); the core's slot is None.
Children are ordered by slot. Costs follow the thesis:

- adding or removing a node: 1;
- relabelling a node: 1 if its type differs, plus 1 if its slot in the parent differs
  ("attaching a node to a different parent slot"), so a node that changes both costs 2,
  the same as removing it and adding the new one.

Moving a whole subtree to another slot of the same parent costs 1 (only its top node is
relabelled). Orientation, colour, parameters, ids and the brain are ignored. The label cost
is a metric and insertions and removals cost the same, so the distance is a metric too:
0 only for equal trees, symmetric, and it obeys the triangle inequality.
"""

from __future__ import annotations

from genome.body import Body, Part
from genome.parts import PartType

try:
    from apted import APTED, Config
except ImportError as error:  # pragma: no cover - depends on the installed extras
    raise ImportError(
        "the tree edit distance needs apted: pip install 'triangle-of-life[measures]'"
    ) from error


class _Node:
    """A body part reduced to what the distance compares: type, slot and ordered children."""

    __slots__ = ("children", "slot", "type")

    def __init__(self, part_type: PartType, slot: int | None) -> None:
        self.type = part_type
        self.slot = slot
        self.children: list[_Node] = []


def _label_tree(root: Part) -> _Node:
    """The labelled tree of a body, built without recursion (deep chains are fine)."""
    top = _Node(root.type, None)
    stack: list[tuple[Part, _Node]] = [(root, top)]
    while stack:
        part, node = stack.pop()
        for slot, child in sorted(part.children, key=lambda sc: sc[0]):
            child_node = _Node(child.type, slot)
            node.children.append(child_node)
            stack.append((child, child_node))
    return top


class _Costs(Config):  # type: ignore[misc]
    """APTED costs: insert and delete 1 (its defaults), relabel by type and slot."""

    def rename(self, a: _Node, b: _Node) -> int:
        return int(a.type is not b.type) + int(a.slot != b.slot)

    def children(self, node: _Node) -> list[_Node]:
        return node.children


def tree_edit_distance(a: Body, b: Body) -> int:
    """Number of edits (add, remove, retype, re-slot a part) that turn body a into body b."""
    distance = APTED(_label_tree(a.root), _label_tree(b.root), _Costs()).compute_edit_distance()
    return round(float(distance))
