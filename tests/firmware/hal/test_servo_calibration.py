from __future__ import annotations

import math

import numpy as np
import pytest

from firmware.hal.servo_calibration import ServoCalibration
from genome.parts import MG90S

R = math.radians(45.0)


def test_defaults_come_from_the_servo_catalogue() -> None:
    cal = ServoCalibration(0)
    assert cal.pulse_at_zero_us == MG90S.neutral_pulse_us
    half_span = MG90S.pulse_us_per_rad * MG90S.range_rad
    assert cal.pulse_at_minus_us == pytest.approx(MG90S.neutral_pulse_us - half_span)
    assert cal.pulse_at_plus_us == pytest.approx(MG90S.neutral_pulse_us + half_span)
    assert cal.range_rad == MG90S.range_rad
    assert cal.pulse_us(0.0) == pytest.approx(MG90S.neutral_pulse_us)
    assert cal.pulse_us(R / 2) == pytest.approx(MG90S.neutral_pulse_us + half_span / 2)


def test_piecewise_linear_through_three_points() -> None:
    cal = ServoCalibration(
        3, pulse_at_minus_us=900.0, pulse_at_zero_us=1400.0, pulse_at_plus_us=2300.0
    )
    assert cal.pulse_us(-R) == pytest.approx(900.0)
    assert cal.pulse_us(-R / 2) == pytest.approx(1150.0)
    assert cal.pulse_us(R / 2) == pytest.approx(1850.0)
    assert cal.pulse_us(R) == pytest.approx(2300.0)


def test_every_command_is_clamped_to_the_safe_range() -> None:
    cal = ServoCalibration(0, pulse_at_minus_us=900.0, pulse_at_plus_us=2100.0, trim_rad=0.2)
    for angle in np.linspace(-10.0, 10.0, 401):
        assert 900.0 <= cal.pulse_us(float(angle)) <= 2100.0
    assert cal.pulse_us(1e9) == 2100.0
    assert cal.pulse_us(-1e9) == 900.0
    with pytest.raises(ValueError, match="not finite"):
        cal.pulse_us(math.nan)


def test_inversion_and_trim() -> None:
    plain = ServoCalibration(0)
    inverted = ServoCalibration(0, inverted=True)
    trimmed = ServoCalibration(0, trim_rad=0.1)
    assert inverted.pulse_us(0.3) == pytest.approx(plain.pulse_us(-0.3))
    assert trimmed.pulse_us(0.0) == pytest.approx(plain.pulse_us(0.1))
    both = ServoCalibration(0, inverted=True, trim_rad=0.1)
    assert both.pulse_us(0.3) == pytest.approx(plain.pulse_us(-0.2))
    # The hinge limits move with trim, so the slew tracker knows where the clamp is.
    assert trimmed.angle_limits_rad == pytest.approx((-R - 0.1, R - 0.1))


def test_angle_of_pulse_inverts_pulse_of_angle() -> None:
    cal = ServoCalibration(
        1, pulse_at_minus_us=850.0, pulse_at_plus_us=2250.0, inverted=True, trim_rad=-0.05
    )
    low, high = cal.angle_limits_rad
    for angle in np.linspace(low, high, 31):
        assert cal.angle_rad(cal.pulse_us(float(angle))) == pytest.approx(float(angle))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"pulse_at_minus_us": 2200.0, "pulse_at_plus_us": 800.0}, "increase"),
        ({"pulse_at_plus_us": 2700.0}, "500..2500"),
        ({"trim_rad": 1.0}, "trim"),
        ({"range_rad": 0.0}, "range_rad"),
    ],
)
def test_bad_calibrations_name_the_channel(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ValueError, match=f"servo channel 5: .*{message}"):
        ServoCalibration(5, **kwargs)  # type: ignore[arg-type]
