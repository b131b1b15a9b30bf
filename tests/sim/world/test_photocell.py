"""The photocell model: 85 % at the fertile radius, falling with distance, not with tilt."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from sim.world.photocell import SENSOR_HEIGHT_M, PhotocellModel
from sim.world.scene import ARENA_LEDS

CX = sum(led[0] for led in ARENA_LEDS) / len(ARENA_LEDS)
CY = sum(led[1] for led in ARENA_LEDS) / len(ARENA_LEDS)
REACH = math.hypot(CX, CY)


def on_diagonal(distance_m: float) -> tuple[float, float]:
    return CX - CX / REACH * distance_m, CY - CY / REACH * distance_m


def test_the_threshold_is_read_at_the_fertile_radius() -> None:
    model = PhotocellModel.for_fertile_radius(ARENA_LEDS, 0.45, 0.85)
    assert model.level_at(*on_diagonal(0.45)) == pytest.approx(0.85)
    assert model.level_at(*on_diagonal(0.40)) > 0.85 > model.level_at(*on_diagonal(0.50))


def test_the_reading_falls_with_distance_across_the_arena() -> None:
    model = PhotocellModel.for_fertile_radius(ARENA_LEDS, 0.45, 0.85)
    levels = [model.level_at(*on_diagonal(d)) for d in np.linspace(0.1, 2.5, 25)]
    assert all(a > b for a, b in itertools.pairwise(levels))
    # A 0.1 m step towards the LEDs gains at least 1 % anywhere up to the far starts.
    assert min(a - b for a, b in itertools.pairwise(levels)) > 0.01
    assert levels[-1] > 0.3


def test_a_few_degrees_of_tilt_barely_change_the_reading() -> None:
    model = PhotocellModel.for_fertile_radius(ARENA_LEDS, 0.45, 0.85)
    x, y = on_diagonal(1.5)
    point = np.array([x, y, SENSOR_HEIGHT_M])
    tilt = math.radians(6.0)
    away = np.array([-CX / REACH * math.sin(tilt), -CY / REACH * math.sin(tilt), math.cos(tilt)])
    up = model.level(point, np.array([0.0, 0.0, 1.0]))
    assert abs(model.level(point, away) - up) < 0.03
    with pytest.raises(ValueError, match="threshold"):
        PhotocellModel.for_fertile_radius(ARENA_LEDS, 0.45, 1.2)
