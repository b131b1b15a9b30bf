"""The servo path's plain loops give exactly what the numpy and scalar forms give."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import ArrayLike

from firmware.hal import pca9685 as pca
from firmware.hal.mock.chips import MockPCA9685
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.smbus import MockSMBus
from firmware.hal.servo_calibration import CalibrationTable
from firmware.hal.servos import ServoBank
from tests.firmware.hal.test_fast_paths import Recorder, random_calibrations

DT = 0.02


def test_rounded_pulses_are_the_table_pulses_rounded_half_to_even() -> None:
    rng = np.random.default_rng(21)
    for _ in range(20):
        table = CalibrationTable(random_calibrations(rng, range(16)))
        for _ in range(50):
            angles = rng.uniform(-2.0, 2.0, 16)  # past the ends too
            expected = np.rint(table.pulses_us(angles)).astype(np.int64).tolist()
            assert table.rounded_pulses_us(angles.tolist()) == expected
    with pytest.raises(ValueError, match="finite"):
        table.rounded_pulses_us([0.0] * 15 + [float("inf")])


def test_pulse_counts_of_is_pulse_counts_of_each() -> None:
    clock = ManualClock()
    driver = pca.PCA9685(MockSMBus([MockPCA9685()], clock=clock), sleep=clock.sleep)
    pulses = [*range(0, 3000, 7), 1e6, -5.0, 1499.5, 1500.25]
    assert driver.pulse_counts_of(pulses) == [driver.pulse_counts(p) for p in pulses]
    counts = driver.pulse_counts_of(pulses)
    assert min(counts) == 0 and max(counts) == pca.STEPS - 1


@pytest.mark.parametrize("kind", ["list", "int array", "float32 array", "strided view"])
def test_bank_takes_any_array_like_of_targets_alike(kind: str) -> None:
    rng = np.random.default_rng(4)
    calibrations = random_calibrations(rng, range(6))
    reference, other = Recorder(), Recorder()
    banks = [
        ServoBank(recorder, calibrations, ramp_time_s=0.1, enable_interval_s=0.02)
        for recorder in (reference, other)
    ]
    for _ in range(30):
        steps = rng.integers(-2, 3, 6)  # whole steps: exact in every form below
        wanted = steps / 2.0
        given: ArrayLike = {
            "list": wanted.tolist(),
            "int array": steps,
            "float32 array": wanted.astype(np.float32),
            "strided view": np.repeat(wanted, 2)[::2],
        }[kind]
        expected = banks[0].command(wanted if kind != "int array" else steps * 1.0, DT)
        assert banks[1].command(given, DT).tolist() == expected.tolist()
    assert other.ticks == reference.ticks


def test_bank_rejects_bad_float_arrays_like_any_other_targets() -> None:
    bank = ServoBank(Recorder(), random_calibrations(np.random.default_rng(1), range(3)))
    with pytest.raises(ValueError, match="non-finite"):
        bank.command(np.array([0.1, np.nan, 0.0]), DT)
    with pytest.raises(ValueError, match="3 values"):
        bank.command(np.zeros(4), DT)
    with pytest.raises(ValueError, match="dt must be > 0"):
        bank.command(np.zeros(3), 0.0)


def test_remembered_counts_follow_the_period_and_stay_bounded() -> None:
    clock = ManualClock()
    driver = pca.PCA9685(MockSMBus([MockPCA9685()], clock=clock), sleep=clock.sleep)
    before = driver.pulse_counts_of([1500, 1500.0, 2000])
    driver.oscillator_hz *= 1.05  # a measured oscillator: another period, other counts
    after = driver.pulse_counts_of([1500, 1500.0, 2000])
    assert after == [driver.pulse_counts(p) for p in (1500, 1500.0, 2000)] != before
    widths = [500.0 + 0.25 * i for i in range(3 * pca.COUNTS_TABLE_MAX)]
    for start in range(0, len(widths), 16):
        chunk = widths[start : start + 16]
        assert driver.pulse_counts_of(chunk) == [driver.pulse_counts(p) for p in chunk]
    assert len(driver._counts) <= pca.COUNTS_TABLE_MAX + 16


@pytest.mark.parametrize("ramp_s", [0.0, 0.7])
def test_speed_limits_ramp_like_the_array_formula(ramp_s: float) -> None:
    bank = ServoBank(Recorder(), random_calibrations(np.random.default_rng(2), range(9)))
    bank.ramp_time_s, bank.enable_interval_s = ramp_s, 0.13
    for _ in range(120):
        bank.command(np.zeros(9), 0.013)
        since = bank._since_start - bank.enable_interval_s * np.arange(9)
        if ramp_s == 0.0:
            fraction = (since >= 0.0).astype(float)
        else:
            fraction = np.clip(since / ramp_s, 0.0, 1.0)
        assert bank.speed_limits().tolist() == (bank.max_speed_rad_s * fraction).tolist()
