"""The interface every brain implements, so the runtime, the learners and the twin can swap them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, slots=True)
class SensorReadings:
    """What a brain may read at a tick (SI units); None where a sensor is absent or stale."""

    acceleration: tuple[float, float, float] | None = None  # m/s^2, core frame
    rotation_rate: tuple[float, float, float] | None = None  # rad/s, core frame
    light: float | None = None  # normalised 0..1


NO_SENSORS = SensorReadings()


class Brain(Protocol):
    """A controller for n active hinges (depth-first body order = servo-channel order)."""

    @property
    def hinge_count(self) -> int:
        """Number of hinge targets produced per tick."""
        ...

    def reset(self) -> None:
        """Return to the brain's initial internal state (time origin, oscillator states)."""
        ...

    def step(
        self, t: float, dt: float, sensors: SensorReadings = NO_SENSORS
    ) -> NDArray[np.float64]:
        """Hinge targets (rad, within +-hinge range) at time t, dt after the previous tick."""
        ...
