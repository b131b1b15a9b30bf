"""A photocell's view of the mating LEDs: irradiance through a CdS cell in a voltage divider.

The 2016 robots read a photocell (light-dependent resistor) through a PCF8591 ADC. A CdS
cell's resistance falls as a power of the irradiance, R ~ E^-gamma (gamma about 0.7), so the
divider's normalised reading is E^gamma / (E^gamma + E_half^gamma): a sigmoid in log E that
spans the arena instead of the bare inverse-square falloff, which is flat (a few percent)
everywhere but within centimetres of the LEDs. E is the sum over LEDs of
response(theta) / d^2 (m^-2). The cell looks up through the core's translucent lid, which
diffuses: its angular response is the cardioid (1 + cos theta) / 2 rather than a bare
cosine. The arena's LEDs are only 0.14 m above a lid, a few degrees above its horizon from
metres away, so a bare cosine would read ambient whenever the core tilts a few degrees away
from them (gait rocking): the reading would follow the tilt, not the distance.
`PhotocellModel.for_fertile_radius` picks E_half so that a sensor on a core lid reads
`threshold` (the thesis' 85 % of the maximum, the maximum being the reading at the LEDs) at
a given floor distance from the LEDs' middle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.world.light import LightModel, Point, Vec3

CDS_GAMMA = 0.7
SENSOR_HEIGHT_M = 0.06  # a core lid's photocell above the floor


def irradiance(leds: tuple[Vec3, ...], point: Vec3, facing: Vec3) -> float:
    """Sum over LEDs of (1 + cos theta) / 2 / d^2 at a sensor behind a diffusing lid (m^-2,
    LEDs of unit intensity)."""
    px, py, pz = point
    fx, fy, fz = facing
    norm = max(math.sqrt(fx * fx + fy * fy + fz * fz), 1e-12)
    total = 0.0
    for lx, ly, lz in leds:
        dx, dy, dz = lx - px, ly - py, lz - pz
        distance = max(math.sqrt(dx * dx + dy * dy + dz * dz), 1e-3)
        cosine = (fx * dx + fy * dy + fz * dz) / (norm * distance)
        total += 0.5 * (1.0 + cosine) / (distance * distance)
    return total


@dataclass(frozen=True)
class PhotocellModel(LightModel):
    """LEDs seen through a CdS photocell divider (see the module docstring)."""

    half_irradiance: float = 1.0
    gamma: float = CDS_GAMMA

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (self.half_irradiance > 0.0 and self.gamma > 0.0):
            raise ValueError("half_irradiance and gamma must be > 0")

    def level(self, point: Point, facing: Point) -> float:
        """The normalised reading (0..1) of a photocell at `point` looking along `facing`."""
        p = (float(point[0]), float(point[1]), float(point[2]))
        f = (float(facing[0]), float(facing[1]), float(facing[2]))
        e = irradiance(self.leds, p, f) ** self.gamma
        reading = e / (e + self.half_irradiance**self.gamma)
        return float(min(max(self.ambient + (1.0 - self.ambient) * reading, 0.0), 1.0))

    def level_at(self, x: float, y: float, height: float = SENSOR_HEIGHT_M) -> float:
        """The reading of an upward-looking sensor at floor point (x, y)."""
        return self.level(np.array([x, y, height]), np.array([0.0, 0.0, 1.0]))

    @classmethod
    def for_fertile_radius(
        cls,
        leds: tuple[Vec3, ...],
        radius_m: float,
        threshold: float,
        ambient: float = 0.02,
        gamma: float = CDS_GAMMA,
    ) -> PhotocellModel:
        """The model whose reading is `threshold` at `radius_m` (floor) from the LEDs' middle,
        on the line from the arena towards them."""
        if not leds:
            raise ValueError("a photocell model needs at least one LED")
        if not ambient < threshold < 1.0:
            raise ValueError(f"threshold {threshold} must lie between ambient and 1")
        cx = sum(led[0] for led in leds) / len(leds)
        cy = sum(led[1] for led in leds) / len(leds)
        # Step back from the LEDs along the diagonal towards the arena's origin.
        reach = math.hypot(cx, cy)
        x, y = cx - cx / reach * radius_m, cy - cy / reach * radius_m
        e = irradiance(leds, (x, y, SENSOR_HEIGHT_M), (0.0, 0.0, 1.0))
        reading = (threshold - ambient) / (1.0 - ambient)
        half = e * ((1.0 - reading) / reading) ** (1.0 / gamma)
        return cls(leds, ambient=ambient, half_irradiance=half, gamma=gamma)
