"""Benchmark robots as RoboGen text files: the twelve of thesis ch. 4 and the three genome
listings of thesis §5.6 (see README.md here for where each one comes from).

This is the catalogue only (names, files, limits); genome.formats.read_zoo parses a robot.

The number in a ch. 4 name counts the core and the fixed bricks (equivalently: the active
hinges plus one), as in the Revolve robot files the thesis used; spider9 has 17 parts.
"""

from __future__ import annotations

from pathlib import Path

from genome.validation import Limits

_DIR = Path(__file__).resolve().parent

# The twelve robots of the RL PoWER study, thesis ch. 4 (Figure 4.1, Table 4.3).
CH4_SUITE: tuple[str, ...] = (
    "spider9",
    "spider13",
    "spider17",
    "gecko7",
    "gecko12",
    "gecko17",
    "snake5",
    "snake7",
    "snake9",
    "babyA",
    "babyB",
    "babyC",
)
_NAMES: tuple[str, ...] = (*CH4_SUITE, "listing-spider", "listing-gecko", "listing-child")

# The large ch. 4 robots exceed Table 3.1 (up to 33 parts, 16 servos): they are checked
# against ch. 10's 50-part limit and the hat's 16 servo channels instead.
ZOO_LIMITS = Limits(max_parts=50, max_outputs=16)


def names() -> tuple[str, ...]:
    """Names of the zoo robots, ch. 4 robots first, then the §5.6 listings."""
    return _NAMES


def path(name: str) -> Path:
    """The RoboGen text file of a zoo robot; KeyError lists the known names."""
    if name not in _NAMES:
        raise KeyError(f"no zoo robot {name!r}; known: {', '.join(_NAMES)}")
    return _DIR / f"{name}.txt"
