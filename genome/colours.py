"""Part colours: heredity markers (thesis §5.6), named as in the listings or as #rrggbb."""

from __future__ import annotations

import re

# Named colours of the thesis listings and common filament colours, as 0-255 RGB.
PALETTE: dict[str, tuple[int, int, int]] = {
    "BLUE": (10, 66, 184),
    "GREEN": (34, 139, 34),
    "WHITE": (250, 250, 250),
    "RED": (200, 30, 30),
    "YELLOW": (240, 200, 20),
    "ORANGE": (240, 120, 20),
    "BLACK": (20, 20, 20),
    "GREY": (128, 128, 128),
    "PURPLE": (120, 40, 160),
    "CYAN": (20, 180, 200),
    "PINK": (240, 120, 170),
    "BROWN": (120, 72, 30),
}

_HEX = re.compile(r"^#[0-9a-f]{6}$")
_NAME = re.compile(r"^[A-Z][A-Z_]*$")


def normalise_colour(word: str) -> str:
    """Canonical spelling of a colour: an upper-case name or lower-case #rrggbb."""
    w = word.strip()
    if _HEX.match(w.lower()):
        return w.lower()
    if _NAME.match(w.upper()) and w.isalpha():
        return w.upper()
    raise ValueError(f"not a colour: {word!r} (a name like BLUE or #rrggbb)")


def colour_rgb(colour: str) -> tuple[int, int, int]:
    """0-255 RGB of a canonical colour; unknown names are grey."""
    if colour.startswith("#"):
        return (int(colour[1:3], 16), int(colour[3:5], 16), int(colour[5:7], 16))
    return PALETTE.get(colour, PALETTE["GREY"])


def colour_from_rgb(rgb: tuple[int, int, int]) -> str:
    """The palette name of an exact RGB, else #rrggbb."""
    for name, value in PALETTE.items():
        if value == rgb:
            return name
    return "#{:02x}{:02x}{:02x}".format(*rgb)
