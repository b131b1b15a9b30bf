"""Per-servo calibration: hinge angle (rad) to pulse width (us), clamped to the safe range.

Three measured points (the pulse at -range, 0 and +range) define a piecewise-linear map, so
a servo whose two halves differ is still right at both ends. Inversion (servo mounted the
other way round) and trim (horn a little off straight) are applied before the map, and the
result is ALWAYS clamped into the calibrated pulse interval: nothing above this module can
drive a servo past its end points.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genome.parts import MG90S

SERVO_FREQUENCY_HZ = 50.0  # the servo refresh rate (and the runtime's tick)
# What pigpio accepts (and what hobby servos tolerate at all).
PULSE_LIMITS_US = (500.0, 2500.0)


def _default_pulse(angle_rad: float) -> float:
    return MG90S.neutral_pulse_us + MG90S.pulse_us_per_rad * angle_rad


@dataclass(frozen=True)
class ServoCalibration:
    """How one servo turns: output channel, pulses at -range/0/+range, inversion and trim."""

    channel: int
    pulse_at_minus_us: float = _default_pulse(-MG90S.range_rad)
    pulse_at_zero_us: float = MG90S.neutral_pulse_us
    pulse_at_plus_us: float = _default_pulse(MG90S.range_rad)
    inverted: bool = False
    trim_rad: float = 0.0
    range_rad: float = MG90S.range_rad

    def __post_init__(self) -> None:
        where = f"servo channel {self.channel}"
        if self.channel < 0:
            raise ValueError(f"{where}: channel must be >= 0")
        if not (math.isfinite(self.range_rad) and self.range_rad > 0.0):
            raise ValueError(f"{where}: range_rad must be > 0, got {self.range_rad}")
        points = (self.pulse_at_minus_us, self.pulse_at_zero_us, self.pulse_at_plus_us)
        low, high = PULSE_LIMITS_US
        if not all(math.isfinite(p) and low <= p <= high for p in points):
            raise ValueError(f"{where}: pulses {points} must lie in {low:.0f}..{high:.0f} us")
        if not points[0] < points[1] < points[2]:
            raise ValueError(
                f"{where}: pulses must increase from -range to +range, got {points} "
                "(use inverted=True for a servo that turns the other way)"
            )
        if not (math.isfinite(self.trim_rad) and abs(self.trim_rad) < self.range_rad):
            raise ValueError(f"{where}: |trim_rad| must be < range_rad, got {self.trim_rad}")

    @property
    def safe_pulse_range_us(self) -> tuple[float, float]:
        """The pulse interval no command ever leaves."""
        return (self.pulse_at_minus_us, self.pulse_at_plus_us)

    @property
    def angle_limits_rad(self) -> tuple[float, float]:
        """The hinge angles (before inversion and trim) that map onto the safe pulse range."""
        ends = sorted(self._hinge_angle(a) for a in (-self.range_rad, self.range_rad))
        return (ends[0], ends[1])

    def servo_angle_rad(self, angle_rad: float) -> float:
        """The servo's own angle for a hinge angle: inversion then trim, clamped to +-range."""
        if not math.isfinite(angle_rad):
            raise ValueError(f"servo channel {self.channel}: angle {angle_rad} is not finite")
        turned = -angle_rad if self.inverted else angle_rad
        return min(max(turned + self.trim_rad, -self.range_rad), self.range_rad)

    def pulse_us(self, angle_rad: float) -> float:
        """The pulse width (us) for a hinge angle (rad), inside the safe pulse range."""
        servo = self.servo_angle_rad(angle_rad)
        if servo >= 0.0:
            pulse = self.pulse_at_zero_us + (self.pulse_at_plus_us - self.pulse_at_zero_us) * (
                servo / self.range_rad
            )
        else:
            pulse = self.pulse_at_zero_us + (self.pulse_at_zero_us - self.pulse_at_minus_us) * (
                servo / self.range_rad
            )
        low, high = self.safe_pulse_range_us
        return min(max(pulse, low), high)

    def angle_rad(self, pulse_us: float) -> float:
        """The hinge angle a pulse width commands (the inverse of pulse_us, for the twin)."""
        low, high = self.safe_pulse_range_us
        pulse = min(max(pulse_us, low), high)
        if pulse >= self.pulse_at_zero_us:
            span = self.pulse_at_plus_us - self.pulse_at_zero_us
        else:
            span = self.pulse_at_zero_us - self.pulse_at_minus_us
        servo = (pulse - self.pulse_at_zero_us) / span * self.range_rad
        return self._hinge_angle(servo)

    def _hinge_angle(self, servo_angle_rad: float) -> float:
        turned = servo_angle_rad - self.trim_rad
        return -turned if self.inverted else turned


class CalibrationTable:
    """Several servos' calibrations as arrays, to compute all their pulse widths at once.

    Each element goes through exactly the arithmetic of ServoCalibration (same operations in
    the same order, in float64), so the results are bit-for-bit the scalar ones, including the
    clamp into each servo's safe pulse range.
    """

    def __init__(self, calibrations: Sequence[ServoCalibration]) -> None:
        self.calibrations = tuple(calibrations)
        cals = self.calibrations
        self.channels = np.array([c.channel for c in cals], dtype=np.intp)
        self._sign = np.array([-1.0 if c.inverted else 1.0 for c in cals])
        self._trim = np.array([c.trim_rad for c in cals])
        self._range = np.array([c.range_rad for c in cals])
        self._neg_range = -self._range
        self._minus = np.array([c.pulse_at_minus_us for c in cals])
        self._zero = np.array([c.pulse_at_zero_us for c in cals])
        self._plus = np.array([c.pulse_at_plus_us for c in cals])
        self._plus_span = self._plus - self._zero
        self._minus_span = self._zero - self._minus
        limits = [c.angle_limits_rad for c in cals]
        self.angle_low = np.array([low for low, _ in limits])
        self.angle_high = np.array([high for _, high in limits])
        # Per servo, for the plain loop: sign, trim, range, zero, +span, -span, min, max pulse.
        self._rows = list(
            zip(
                self._sign.tolist(),
                self._trim.tolist(),
                self._range.tolist(),
                self._zero.tolist(),
                self._plus_span.tolist(),
                self._minus_span.tolist(),
                self._minus.tolist(),
                self._plus.tolist(),
                strict=True,
            )
        )

    def __len__(self) -> int:
        return len(self.calibrations)

    def pulses_us(self, angles_rad: NDArray[np.float64]) -> NDArray[np.float64]:
        """Each servo's pulse width (us) for its hinge angle, inside its safe pulse range."""
        if not np.isfinite(angles_rad).all():
            raise ValueError(f"servo angles {angles_rad.tolist()} are not all finite")
        # np.minimum(np.maximum(...)) is np.clip without its Python-level overhead.
        servo = np.minimum(
            np.maximum(self._sign * angles_rad + self._trim, self._neg_range), self._range
        )
        span = np.where(servo >= 0.0, self._plus_span, self._minus_span)
        pulse: NDArray[np.float64] = self._zero + span * (servo / self._range)
        np.minimum(np.maximum(pulse, self._minus, out=pulse), self._plus, out=pulse)
        return pulse

    def rounded_pulses_us(self, angles_rad: Sequence[float]) -> list[int]:
        """`pulses_us` rounded to whole microseconds (half to even, like np.rint).

        The same arithmetic element by element in a plain loop: for a robot's 16 servos at
        most this is cheaper than numpy's per-call overhead.
        """
        out = []
        # Conditional expressions are min(max(x, low), high) without two builtin calls.
        for angle, (sign, trim, top, zero, plus_span, minus_span, low, high) in zip(
            angles_rad, self._rows, strict=True
        ):
            if not math.isfinite(angle):
                raise ValueError(f"servo angles {list(angles_rad)} are not all finite")
            servo = sign * angle + trim
            servo = -top if -top > servo else servo
            servo = top if top < servo else servo
            pulse = zero + (plus_span if servo >= 0.0 else minus_span) * (servo / top)
            pulse = low if low > pulse else pulse
            out.append(round(high if high < pulse else pulse))
        return out
