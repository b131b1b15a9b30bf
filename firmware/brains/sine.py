"""Plain sine brain, angle_i = offset + amplitude * sin(2 pi f t + phase_i): tests, servo checks."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from firmware.brains.base import NO_SENSORS, SensorReadings
from firmware.brains.json_fields import (
    as_float,
    as_list,
    field,
    require_kind,
    require_object,
)
from genome.parts import HINGE_RANGE_RAD

KIND = "sine"


@dataclass(frozen=True)
class SinePolicy:
    """Amplitude and offset (rad), frequency (Hz) and one phase offset (rad) per hinge."""

    amplitude_rad: float
    frequency_hz: float
    phases_rad: tuple[float, ...]
    offset_rad: float = 0.0

    def __post_init__(self) -> None:
        as_float(self.amplitude_rad, "sine amplitude_rad", 0.0, HINGE_RANGE_RAD)
        as_float(self.frequency_hz, "sine frequency_hz", low=0.0)
        as_float(self.offset_rad, "sine offset_rad", -HINGE_RANGE_RAD, HINGE_RANGE_RAD)
        phases = tuple(as_float(p, f"sine phases_rad[{i}]") for i, p in enumerate(self.phases_rad))
        if not phases:
            raise ValueError("sine phases_rad: needs one phase per hinge, got none")
        object.__setattr__(self, "phases_rad", phases)

    @classmethod
    def travelling_wave(
        cls, hinge_count: int, amplitude_rad: float, frequency_hz: float
    ) -> SinePolicy:
        """Phases spread evenly over one cycle along the hinge order (a wave down the body)."""
        if hinge_count < 1:
            raise ValueError(f"sine hinge_count: {hinge_count} < 1")
        phases = tuple(2.0 * math.pi * i / hinge_count for i in range(hinge_count))
        return cls(amplitude_rad, frequency_hz, phases)

    @property
    def hinge_count(self) -> int:
        """Number of hinges driven."""
        return len(self.phases_rad)

    def to_json(self) -> dict[str, Any]:
        """The brain genome: {"kind": "sine", "amplitude_rad", "frequency_hz", ...}."""
        return {
            "kind": KIND,
            "amplitude_rad": self.amplitude_rad,
            "frequency_hz": self.frequency_hz,
            "offset_rad": self.offset_rad,
            "phases_rad": list(self.phases_rad),
        }

    @classmethod
    def from_json(cls, data: Any, where: str = "brain") -> SinePolicy:
        """Parse a sine brain genome; ValueError naming the bad field."""
        obj = require_object(data, where)
        require_kind(obj, KIND, where)
        amplitude = as_float(
            field(obj, "amplitude_rad", where), f"{where}.amplitude_rad", 0.0, HINGE_RANGE_RAD
        )
        frequency = as_float(field(obj, "frequency_hz", where), f"{where}.frequency_hz", low=0.0)
        offset = as_float(
            obj.get("offset_rad", 0.0), f"{where}.offset_rad", -HINGE_RANGE_RAD, HINGE_RANGE_RAD
        )
        raw_phases = as_list(field(obj, "phases_rad", where), f"{where}.phases_rad")
        if not raw_phases:
            raise ValueError(f"{where}.phases_rad: needs one phase per hinge, got none")
        phases = tuple(as_float(p, f"{where}.phases_rad[{i}]") for i, p in enumerate(raw_phases))
        return cls(amplitude, frequency, phases, offset)


class SineBrain:
    """Plays a SinePolicy; outputs are clamped to the hinge range."""

    def __init__(self, policy: SinePolicy, hinge_range_rad: float = HINGE_RANGE_RAD) -> None:
        as_float(hinge_range_rad, "sine hinge_range_rad", low=0.0, low_open=True)
        self._policy = policy
        self._range = hinge_range_rad
        self._omega = 2.0 * math.pi * policy.frequency_hz
        self._phases = np.array(policy.phases_rad, dtype=np.float64)
        self._t0: float | None = None

    @property
    def policy(self) -> SinePolicy:
        """The policy being played."""
        return self._policy

    @property
    def hinge_count(self) -> int:
        """Number of hinge targets per tick."""
        return self._policy.hinge_count

    def reset(self) -> None:
        """Restart: the next step's time becomes t = 0."""
        self._t0 = None

    def step(
        self, t: float, dt: float, sensors: SensorReadings = NO_SENSORS
    ) -> NDArray[np.float64]:
        """Hinge angles (rad) at time t, counted from the first step after reset()."""
        if self._t0 is None:
            self._t0 = t
        angle = self._omega * (t - self._t0)
        raw = self._policy.offset_rad + self._policy.amplitude_rad * np.sin(angle + self._phases)
        result: NDArray[np.float64] = np.clip(raw, -self._range, self._range)
        return result
