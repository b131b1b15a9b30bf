"""The twin's PCA9685 decodes block writes like channel writes, and forgets on mode changes."""

from __future__ import annotations

import numpy as np
import pytest

from firmware.config import HardwareConfig, RobotConfig, ServoConfig
from firmware.hal import pca9685 as pca
from firmware.hal.servo_calibration import ServoCalibration
from sim.twin.buses import TwinChips, TwinPi, TwinSMBus


def twin(channels: list[int]) -> tuple[TwinChips, TwinPi, pca.PCA9685]:
    calibrations = [ServoCalibration(c, inverted=c % 2 == 1, trim_rad=0.01 * c) for c in channels]
    hardware = HardwareConfig(
        servo_backend="pca9685",
        servos=tuple(ServoConfig(c) for c in calibrations),
        led=type(HardwareConfig().led)(enabled=False),
    )
    config = RobotConfig(name="twin-buses", marker_id=1, hardware=hardware)
    chips = TwinChips(config, 0.02, 9.81, np.random.default_rng(0))
    driver = pca.PCA9685(TwinSMBus(chips.chip_list, lambda: 0.0), sleep=lambda s: None)
    driver.setup()
    return chips, TwinPi(), driver


def expected(chips: TwinChips, channels: list[int]) -> list[float | None]:
    assert chips.pca is not None
    out: list[float | None] = []
    for channel, cal in zip(channels, chips.config.hardware.calibrations, strict=True):
        pulse = chips.pca.pulse_us(channel)
        out.append(None if pulse is None else cal.angle_rad(pulse))
    return out


def test_block_and_channel_writes_give_the_same_joint_targets() -> None:
    channels = [0, 1, 2, 3, 4, 5, 6, 7, 9, 10]
    chips, pi, driver = twin(channels)
    assert chips.servo_targets(pi) == [None] * len(channels)
    rng = np.random.default_rng(2)
    for _ in range(30):
        counts = rng.integers(180, 460, len(channels)).tolist()
        driver.set_channels(0, counts[:8])
        driver.set_channels(9, counts[8:])
        assert chips.pca is not None and chips.pca.changed == {*range(8), 9, 10}
        by_block = chips.servo_targets(pi)
        assert by_block == expected(chips, channels)
        for channel, count in zip(channels, counts, strict=True):
            on = pca.stagger_on(channel)
            driver.set_pwm(channel, on, (on + count) % pca.STEPS)
        assert chips.servo_targets(pi) == by_block
        assert all(t is not None and abs(t) < 1.0 for t in by_block)


def test_held_channels_cost_nothing_and_mode_writes_are_decoded_again() -> None:
    channels = [0, 1, 2]
    chips, pi, driver = twin(channels)
    driver.set_channels(0, [307, 307, 307])
    first = chips.servo_targets(pi)
    assert first == pytest.approx([0.0, 0.01, -0.02], abs=0.005)  # trim, inversion
    assert chips.pca is not None and chips.pca.changed == set()
    assert chips.servo_targets(pi) == first
    driver.all_off()  # ALL_LED registers: not a channel write
    assert chips.pca.changed is None
    assert chips.servo_targets(pi) == [None, None, None]
    driver.set_channels(0, [307, 307, 307])
    assert chips.servo_targets(pi) == first
    driver.bus.write_byte_data(driver.address, pca.MODE1, pca.MODE1_SLEEP | pca.MODE1_AI)
    assert chips.servo_targets(pi) == [None, None, None]  # asleep: no pulses
