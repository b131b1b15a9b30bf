"""Hypothesis strategies for whole genomes (colours, parameters, brains, lineage) and for
random edits of a file, shared by the genome-format tests."""

from __future__ import annotations

import math
from typing import Any

from hypothesis import strategies as st

from genome.body import Body, Part
from genome.colours import PALETTE
from genome.genome import Genome, Lineage, RoboGenBrain
from genome.parts import PartType, spec

COLOURS = (None, *PALETTE, "#123456", "#ff00aa")
WORD = st.text("abcXYZ019_-", min_size=1, max_size=6)
NUMBER = st.floats(-5, 5, allow_nan=False)


@st.composite
def parts(draw: st.DrawFn, types: tuple[PartType, ...], max_parts: int) -> Part:
    """A core and up to max_parts - 1 random parts below it, with colours and parameters."""
    budget = [draw(st.integers(1, max_parts))]
    counter = [0]

    def build(part_type: PartType) -> Part:
        index = counter[0]
        counter[0] += 1
        budget[0] -= 1
        params: tuple[float, ...] = ()
        if part_type is PartType.PARAMETRIC_JOINT:
            # Whole degrees, so the YAML file's degrees give back exactly these radians.
            params = (
                draw(st.sampled_from((0.02, 0.035, 0.05, 0.1))),
                math.radians(draw(st.integers(-90, 90))),
                math.radians(draw(st.integers(0, 180))),
            )
        children: list[tuple[int, Part]] = []
        for slot in spec(part_type).child_slots:
            if budget[0] > 0 and draw(st.booleans()):
                children.append((slot, build(draw(st.sampled_from(types)))))
        return Part(
            f"p{index}",
            part_type,
            0 if part_type is PartType.CORE else draw(st.integers(0, 3)),
            draw(st.sampled_from(COLOURS)),
            params,
            tuple(children),
        )

    return build(PartType.CORE)


NON_CORE = tuple(t for t in PartType if t is not PartType.CORE)
JSON_SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=5)
)
JSON_DATA: st.SearchStrategy[Any] = st.recursive(
    JSON_SCALARS,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(WORD, inner, max_size=3),
    max_leaves=8,
)


@st.composite
def genomes(draw: st.DrawFn, types: tuple[PartType, ...] = NON_CORE, max_parts: int = 12) -> Genome:
    """A random genome with every optional field sometimes present."""
    body = Body(draw(parts(types, max_parts)))
    brain = draw(st.none() | st.dictionaries(WORD, JSON_DATA, min_size=1, max_size=3))
    robogen = draw(
        st.none()
        | st.builds(
            RoboGenBrain,
            st.lists(st.tuples(WORD, WORD), max_size=2).map(tuple),
            st.lists(
                st.tuples(WORD, st.integers(0, 5), WORD, st.integers(0, 5), NUMBER), max_size=2
            ).map(tuple),
            st.lists(
                st.tuples(
                    WORD,
                    st.integers(0, 5),
                    st.none() | WORD,
                    st.lists(NUMBER, max_size=3).map(tuple),
                ),
                max_size=2,
            ).map(tuple),
        )
    )
    lineage = draw(
        st.builds(
            Lineage,
            st.lists(WORD, max_size=2).map(tuple),
            st.none() | st.integers(0, 2**31),
            st.lists(WORD, max_size=2).map(tuple),
            st.integers(0, 100),
        )
    )
    return Genome(body, draw(st.none() | WORD), brain, robogen, lineage)


@st.composite
def edited(draw: st.DrawFn, text: str) -> str:
    """text after a few random deletions, insertions and replacements of characters."""
    alphabet = st.sampled_from([*" \n\t:{}[],\"'-#&*!|>0123456789abcxyz?%@`\\", "\x00"])
    for _ in range(draw(st.integers(1, 4))):
        if not text:
            break
        i = draw(st.integers(0, len(text) - 1))
        j = draw(st.integers(i, min(len(text), i + 8)))
        action = draw(st.sampled_from(("delete", "insert", "replace")))
        new = draw(st.text(alphabet, min_size=1, max_size=4))
        if action == "delete":
            text = text[:i] + text[j:]
        elif action == "insert":
            text = text[:i] + new + text[i:]
        else:
            text = text[:i] + new + text[j:]
    return text
