"""The router's copper: pads, keep-outs, tracks, vias, nets, design rules and results."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

TOP, BOTTOM = 0, 1
FOREIGN = -2
FREE = -1
MARGIN = 0.012
SOFT_COST = 40.0


@dataclass(frozen=True)
class PadShape:
    """Copper of one pad in board coordinates: centre, size, shape, layers, net ('' = none)."""

    net: str
    x: float
    y: float
    w: float
    h: float
    shape: str
    layers: tuple[int, ...]
    hole: float = 0.0


@dataclass(frozen=True)
class Keepout:
    """A circle no copper may enter (screw heads, unplated holes)."""

    x: float
    y: float
    r: float


@dataclass(frozen=True)
class Track:
    """A straight track segment."""

    net: str
    layer: int
    x1: float
    y1: float
    x2: float
    y2: float
    width: float


@dataclass(frozen=True)
class Via:
    """A through via."""

    net: str
    x: float
    y: float
    size: float
    drill: float


@dataclass(frozen=True)
class NetRoute:
    """What to route for one net: its name, track width and which pads (indices) it joins."""

    net: str
    width: float
    pads: tuple[int, ...]
    taps: tuple[int, ...] = ()
    tap_width: float = 0.3
    pour: bool = False


@dataclass(frozen=True)
class Rules:
    """Grid pitch and copper rules (mm)."""

    grid: float = 0.25
    clearance: float = 0.2
    edge_clearance: float = 0.5
    via_size: float = 0.6
    via_drill: float = 0.3
    via_cost: float = 10.0
    bottom_cost: float = 1.3


@dataclass(frozen=True)
class Result:
    """Tracks and vias laid, and the nets that could not be completed."""

    tracks: tuple[Track, ...]
    vias: tuple[Via, ...]
    failed: tuple[str, ...]
    missed: tuple[tuple[str, float, float], ...] = ()


def shape_distance(
    pad: PadShape, xs: NDArray[np.float64], ys: NDArray[np.float64]
) -> NDArray[np.float64]:
    dx, dy = np.abs(xs - pad.x), np.abs(ys - pad.y)
    if pad.shape == "circle":
        return np.maximum(np.hypot(dx, dy) - pad.w / 2, 0.0)
    if pad.shape == "oval":
        r = min(pad.w, pad.h) / 2
        ax, ay = max(pad.w / 2 - r, 0.0), max(pad.h / 2 - r, 0.0)
        return np.maximum(np.hypot(np.maximum(dx - ax, 0), np.maximum(dy - ay, 0)) - r, 0.0)
    return np.hypot(np.maximum(dx - pad.w / 2, 0), np.maximum(dy - pad.h / 2, 0))


def segment_distance(
    x1: float, y1: float, x2: float, y2: float, xs: NDArray[np.float64], ys: NDArray[np.float64]
) -> NDArray[np.float64]:
    vx, vy = x2 - x1, y2 - y1
    length2 = vx * vx + vy * vy
    if length2 == 0:
        return np.hypot(xs - x1, ys - y1)
    t = np.clip(((xs - x1) * vx + (ys - y1) * vy) / length2, 0.0, 1.0)
    return np.hypot(xs - (x1 + t * vx), ys - (y1 + t * vy))
