"""The light a robot's sensor sees: point LEDs, inverse-square falloff, cosine of incidence.

level = ambient + sum over LEDs of max(0, cos theta) * (saturation_distance / d)^2, clipped to
[0, 1], where d is the distance from the sensor to the LED and theta the angle between the
sensor's facing direction and the direction to the LED (a flat photodiode or photocell);
LEDs radiate evenly. `saturation_distance_m` is the distance at which one LED seen head-on
saturates the sensor (level 1). With the arena's LEDs 0.2 m up and a sensor looking up
through the core's lid, the level passes the thesis' fertility threshold (85 %) within about
0.3 m of the mating corner and is a few percent across the rest of the arena.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Vec3 = tuple[float, float, float]
Point = Sequence[float] | NDArray[np.float64]  # three coordinates


@dataclass(frozen=True)
class LightModel:
    """Point light sources (world metres) and the sensor response."""

    leds: tuple[Vec3, ...]
    saturation_distance_m: float = 0.35
    ambient: float = 0.02

    def __post_init__(self) -> None:
        if not self.saturation_distance_m > 0.0:
            raise ValueError("saturation_distance_m must be > 0")
        if not 0.0 <= self.ambient <= 1.0:
            raise ValueError("ambient must be in [0, 1]")

    def level(self, point: Point, facing: Point) -> float:
        """The normalised light level (0..1) at a sensor at `point` looking along `facing`."""
        total = self.ambient
        px, py, pz = point
        fx, fy, fz = facing
        norm = max(math.sqrt(fx * fx + fy * fy + fz * fz), 1e-12)
        for lx, ly, lz in self.leds:
            dx, dy, dz = lx - px, ly - py, lz - pz
            distance = max(math.sqrt(dx * dx + dy * dy + dz * dz), 1e-3)
            cosine = (fx * dx + fy * dy + fz * dz) / (norm * distance)
            if cosine > 0.0:
                total += cosine * (self.saturation_distance_m / distance) ** 2
        return float(min(max(total, 0.0), 1.0))


NO_LIGHTS = LightModel(())
