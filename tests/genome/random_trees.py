"""Hypothesis strategy for random body trees, built straight from genome.body.Part."""

from __future__ import annotations

from hypothesis import strategies as st

from genome.body import Body, Part
from genome.parts import PartType, default_params, spec

NON_CORE = tuple(t for t in PartType if t is not PartType.CORE)


@st.composite
def bodies(draw: st.DrawFn, max_parts: int = 12, types: tuple[PartType, ...] = NON_CORE) -> Body:
    """A core plus up to max_parts - 1 parts, each hung on a random free slot of an earlier one."""
    n = draw(st.integers(1, max_parts))
    kinds = [PartType.CORE]
    orientations = [0]
    free = [list(spec(PartType.CORE).child_slots)]
    attached: list[list[tuple[int, int]]] = [[]]  # per part: (slot, index of child)
    for index in range(1, n):
        open_parts = [k for k, slots in enumerate(free) if slots]
        if not open_parts:
            break
        parent = draw(st.sampled_from(open_parts))
        slot = draw(st.sampled_from(free[parent]))
        free[parent].remove(slot)
        kind = draw(st.sampled_from(types))
        kinds.append(kind)
        orientations.append(draw(st.integers(0, 3)))
        free.append(list(spec(kind).child_slots))
        attached.append([])
        attached[parent].append((slot, index))
    built: dict[int, Part] = {}
    for k in reversed(range(len(kinds))):  # children have larger indices than parents
        children = tuple((s, built[c]) for s, c in sorted(attached[k]))
        built[k] = Part(
            f"p{k}", kinds[k], orientations[k], None, default_params(kinds[k]), children
        )
    return Body(built[0])
