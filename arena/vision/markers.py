"""ArUco dictionaries by name (DICT_4X4_50 by default) and marker-square geometry."""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray

DEFAULT_DICTIONARY = "DICT_4X4_50"


def marker_dictionary(name: str) -> cv2.aruco.Dictionary:
    """OpenCV's predefined dictionary called `name` (e.g. DICT_4X4_50); ValueError if unknown."""
    code = getattr(cv2.aruco, name, None) if name.startswith("DICT_") else None
    if not isinstance(code, int):
        known = ", ".join(n for n in dir(cv2.aruco) if n.startswith("DICT_"))
        raise ValueError(f"unknown ArUco dictionary {name!r}; known: {known}")
    return cv2.aruco.getPredefinedDictionary(code)


def marker_modules(name: str) -> int:
    """Modules across a marker of this dictionary: its data bits plus the black border."""
    size: int = marker_dictionary(name).markerSize
    return size + 2


def square_corners(x: float, y: float, heading: float, size: float) -> NDArray[np.float64]:
    """A marker square's floor corners in OpenCV order, its top edge facing `heading`."""
    up = np.array([math.cos(heading), math.sin(heading)]) * size / 2
    right = np.array([up[1], -up[0]])
    centre = np.array([x, y])
    return np.array(
        [centre - right + up, centre + right + up, centre + right - up, centre - right - up]
    )


def square_heading(quad: NDArray[np.float64]) -> float:
    """Heading of a marker square (corners in OpenCV order): centre -> middle of top edge.

    Uses all four corners: the bottom-to-top vector plus the left-to-right vector turned
    a quarter towards it (which way that is also covers a mirrored floor frame).
    """
    up = (quad[0] + quad[1] - quad[2] - quad[3]) / 2
    right = (quad[1] - quad[0] + quad[2] - quad[3]) / 2
    turned = np.array([-right[1], right[0]])
    if float(turned @ up) < 0:
        turned = -turned
    vector = up + turned
    return math.atan2(float(vector[1]), float(vector[0]))
