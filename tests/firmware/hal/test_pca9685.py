from __future__ import annotations

import pytest

from firmware.hal import pca9685 as pca
from firmware.hal.buses import DeviceError
from firmware.hal.mock.chips import MockPCA9685
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.smbus import MockSMBus


def rig() -> tuple[MockSMBus, MockPCA9685, pca.PCA9685]:
    clock = ManualClock()
    chip = MockPCA9685()
    bus = MockSMBus([chip], clock=clock)
    return bus, chip, pca.PCA9685(bus, sleep=clock.sleep)


def test_prescale_for_50_hz_is_121() -> None:
    assert pca.prescale_for(50.0) == 121
    with pytest.raises(ValueError, match="PRE_SCALE"):
        pca.prescale_for(5.0)


def test_setup_sequence_sleep_prescale_wake_restart() -> None:
    bus, chip, driver = rig()
    driver.setup()
    mode1_writes = [
        t.data[0] for t in bus.log if t.op == "write_byte_data" and t.register == pca.MODE1
    ]
    assert mode1_writes[0] & pca.MODE1_SLEEP and mode1_writes[0] & pca.MODE1_AI
    assert not mode1_writes[1] & pca.MODE1_SLEEP
    assert mode1_writes[2] & pca.MODE1_RESTART
    order = [(t.op, t.register) for t in bus.log]
    prescale_at = order.index(("write_byte_data", pca.PRE_SCALE))
    assert order.index(("write_i2c_block_data", pca.ALL_LED_ON_L)) < prescale_at
    wake_at = [
        i for i, t in enumerate(bus.log) if t.register == pca.MODE1 and t.op == "write_byte_data"
    ][1]
    assert prescale_at < wake_at
    restart = bus.log[wake_at + 1]
    assert restart.time - bus.log[wake_at].time >= pca.OSCILLATOR_SETTLE_S
    assert chip.registers[pca.PRE_SCALE] == 121
    assert chip.running


def test_1500_us_lands_as_307_counts() -> None:
    _, chip, driver = rig()
    driver.setup()
    driver.set_pulse_us(0, 1500.0)
    on, off, full_on, full_off = chip.counts(0)
    assert (on, off, full_on, full_off) == (0, 307, False, False)
    assert chip.pulse_us(0) == pytest.approx(1500.0, abs=2.5)


def test_channels_are_staggered_and_decode_across_the_wrap() -> None:
    _, chip, driver = rig()
    driver.setup()
    driver.set_pulse_us(15, 2200.0)
    on, off, _, _ = chip.counts(15)
    assert on == 15 * 256 and off < on  # the pulse wraps past the end of the period
    assert chip.pulse_us(15) == pytest.approx(2200.0, abs=2.5)


def test_full_off_relaxes_a_channel() -> None:
    _, chip, driver = rig()
    driver.setup()
    driver.set_pulse_us(3, 1500.0)
    driver.set_full_off(3)
    assert chip.pulse_us(3) is None


def test_a_running_chip_is_restarted_after_the_prescale_change() -> None:
    # The Pi rebooted while the chip kept pulsing: sleeping sets RESTART, setup clears it.
    _bus, chip, driver = rig()
    driver.setup()
    driver.set_pulse_us(0, 1500.0)
    driver.setup()
    assert chip.running and not chip.restart_pending
    assert chip.pulse_us(0) is None  # setup leaves every output off until commanded


def test_without_auto_increment_block_writes_do_not_land() -> None:
    # Guards the emulation itself: a driver that forgot MODE1.AI would be caught.
    bus, chip, _ = rig()
    bus.write_byte_data(0x40, pca.MODE1, 0x01)  # awake, AI clear
    bus.write_i2c_block_data(0x40, pca.LED0_ON_L, [0, 0, 0x33, 0x01])
    assert chip.registers[pca.LED0_ON_L : pca.LED0_ON_L + 4] == [0x01, 0, 0, 0x10]


def test_prescale_is_ignored_while_awake() -> None:
    bus, chip, _ = rig()
    bus.write_byte_data(0x40, pca.MODE1, 0x21)
    bus.write_byte_data(0x40, pca.PRE_SCALE, 121)
    assert chip.registers[pca.PRE_SCALE] == 0x1E


def test_missing_chip_is_a_clear_error() -> None:
    driver = pca.PCA9685(MockSMBus(), sleep=lambda s: None)
    with pytest.raises(DeviceError, match="PCA9685 at 0x40 does not answer"):
        driver.setup()
