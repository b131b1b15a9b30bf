"""Tree edit distance between two bodies (Zhang-Shasha, thesis §3.6 and ch. 10 Appendix B).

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

The algorithm is Zhang and Shasha's (1989), written here rather than taken from the zss
package because zss builds every edit script whether asked or not, which made bushy 30-part
pairs take 25-35 ms against our 20 ms budget; the tests check our distances against zss.
The apted package was tried too and gave asymmetric distances on some pairs.
"""

from __future__ import annotations

from genome.body import Body, Part
from genome.parts import PartType

Label = tuple[PartType, int | None]


def _postorder(root: Part) -> tuple[list[Label], list[int]]:
    """Labels in post-order and, for each node, the post-order index of its leftmost leaf."""
    labels: list[Label] = []
    leftmost: list[int] = []
    # (part, slot, expanded?, index of the first node of its subtree)
    stack: list[tuple[Part, int | None, bool, int]] = [(root, None, False, 0)]
    while stack:
        part, slot, expanded, first = stack.pop()
        if expanded:
            labels.append((part.type, slot))
            leftmost.append(first)
            continue
        # Its subtree will take the next indices; the first one is its leftmost leaf.
        stack.append((part, slot, True, len(labels)))
        for s, child in sorted(part.children, key=lambda sc: sc[0], reverse=True):
            stack.append((child, s, False, 0))
    return labels, leftmost


def _keyroots(leftmost: list[int]) -> list[int]:
    """Nodes with no later node sharing their leftmost leaf (the root included), ascending."""
    last: dict[int, int] = {}
    for i, leaf in enumerate(leftmost):
        last[leaf] = i
    return sorted(last.values())


def tree_edit_distance(a: Body, b: Body) -> int:
    """Number of edits (add, remove, retype, re-slot a part) that turn body a into body b."""
    la, lma = _postorder(a.root)
    lb, lmb = _postorder(b.root)
    n, m = len(la), len(lb)
    tree = [[0] * m for _ in range(n)]
    for i in _keyroots(lma):
        li = lma[i]
        rows = i - li + 2
        for j in _keyroots(lmb):
            lj = lmb[j]
            cols = j - lj + 2
            forest = [[0] * cols for _ in range(rows)]
            for y in range(1, cols):
                forest[0][y] = y
            for x in range(1, rows):
                ai = li + x - 1
                row, above = forest[x], forest[x - 1]
                row[0] = x
                a_type, a_slot = la[ai]
                a_whole = lma[ai] == li
                for y in range(1, cols):
                    bj = lj + y - 1
                    best = min(above[y], row[y - 1]) + 1
                    if a_whole and lmb[bj] == lj:
                        b_type, b_slot = lb[bj]
                        relabel = (a_type is not b_type) + (a_slot != b_slot)
                        best = min(best, above[y - 1] + relabel)
                        tree[ai][bj] = best
                    else:
                        best = min(best, forest[lma[ai] - li][lmb[bj] - lj] + tree[ai][bj])
                    row[y] = best
    return tree[n - 1][m - 1]
