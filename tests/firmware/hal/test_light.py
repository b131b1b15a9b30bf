from __future__ import annotations

import pytest

from firmware.hal.buses import DeviceError
from firmware.hal.light import BH1750, PCF8591, BH1750Mode, PCF8591Photocell, lux_from_bytes
from firmware.hal.mock.chips import MockBH1750, MockPCF8591
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.smbus import MockSMBus


def test_lux_conversion() -> None:
    assert lux_from_bytes(0x01, 0x2C) == pytest.approx(300 / 1.2)
    assert lux_from_bytes(0xFF, 0xFF) == pytest.approx(65535 / 1.2)


def bh1750_rig(
    mode: BH1750Mode = BH1750Mode.HIGH_RES,
) -> tuple[MockSMBus, MockBH1750, BH1750, ManualClock]:
    clock = ManualClock()
    chip = MockBH1750(lux=250.0)
    bus = MockSMBus([chip], clock=clock)
    sensor = BH1750(bus, mode=mode, full_scale_lux=500.0, sleep=clock.sleep, clock=clock)
    return bus, chip, sensor, clock


def test_bh1750_setup_powers_on_resets_and_starts_continuous_mode() -> None:
    bus, _chip, sensor, _ = bh1750_rig()
    sensor.setup()
    assert [t.data for t in bus.log] == [(0x01,), (0x07,), (0x10,)]
    reading = sensor.read()
    assert reading.raw == pytest.approx(250.0, abs=1.0)
    assert reading.level == pytest.approx(0.5, abs=0.002)
    assert not reading.stale


def test_bh1750_without_power_on_measures_nothing() -> None:
    # Guards the emulation: a driver skipping the power-on command would read 0 lx.
    clock = ManualClock()
    chip = MockBH1750(lux=250.0)
    bus = MockSMBus([chip], clock=clock)
    bus.write_byte(0x23, 0x10)
    clock.advance(0.2)
    assert bus.read_i2c_block_data(0x23, 0x10, 2) == [0, 0]


def test_bh1750_reads_are_spaced_by_the_measurement_time() -> None:
    bus, chip, sensor, clock = bh1750_rig()
    sensor.setup()
    sensor.read()
    chip.lux = 600.0
    bus.log.clear()
    clock.advance(0.05)
    assert sensor.read().raw == pytest.approx(250.0, abs=1.0)  # too soon: last value kept
    assert bus.log == []
    clock.advance(0.15)
    sensor.read()  # restarts the measurement that now sees 600 lx
    clock.advance(0.2)
    reading = sensor.read()
    assert reading.raw == pytest.approx(600.0, abs=1.0)
    assert reading.level == 1.0  # clipped at full scale


def test_bh1750_low_resolution_mode() -> None:
    _, _, sensor, _clock = bh1750_rig(BH1750Mode.LOW_RES)
    sensor.setup()
    assert sensor.read().raw == pytest.approx(250.0, abs=4.0)


def test_bh1750_stuck_bus_gives_stale_last_value() -> None:
    bus, _, sensor, clock = bh1750_rig()
    sensor.setup()
    good = sensor.read()
    bus.stick()
    clock.advance(0.2)
    stale = sensor.read()
    assert stale.stale and stale.raw == good.raw and stale.level == good.level


def test_bh1750_missing_is_a_clear_error() -> None:
    sensor = BH1750(MockSMBus(), sleep=lambda s: None)
    with pytest.raises(DeviceError, match="BH1750 at 0x23 does not answer"):
        sensor.setup()


def test_pcf8591_first_byte_is_the_previous_conversion() -> None:
    chip = MockPCF8591(reference_v=3.3)
    bus = MockSMBus([chip])
    chip.set_voltage(0, 3.3)
    bus.write_byte(0x48, 0x00)
    assert bus.read_byte(0x48) == 0x80  # power-up value, not the input
    assert bus.read_byte(0x48) == 255
    chip.set_voltage(0, 0.0)
    assert bus.read_byte(0x48) == 255  # still one conversion behind


def test_pcf8591_driver_keeps_the_second_byte() -> None:
    chip = MockPCF8591(reference_v=3.3)
    bus = MockSMBus([chip])
    adc = PCF8591(bus)
    chip.set_voltage(0, 1.0)
    chip.set_voltage(2, 2.0)
    assert adc.read_code(0) == chip.code_of(1.0)
    assert adc.read_code(2) == chip.code_of(2.0)  # no left-over from channel 0
    assert adc.read_code(0) == chip.code_of(1.0)


def test_photocell_level_is_one_minus_adc_over_255() -> None:
    chip = MockPCF8591(reference_v=3.3)
    bus = MockSMBus([chip])
    cell = PCF8591Photocell(bus, sleep=lambda s: None)
    cell.setup()
    chip.set_voltage(0, 3.3 * 51 / 255)
    reading = cell.read()
    assert reading.raw == 51.0
    assert reading.level == pytest.approx(1 - 51 / 255)
    plain = PCF8591Photocell(bus, inverted=False, sleep=lambda s: None)
    assert plain.read().level == pytest.approx(51 / 255)


def test_photocell_nacks_are_retried_and_stuck_bus_is_stale() -> None:
    chip = MockPCF8591()
    bus = MockSMBus([chip])
    cell = PCF8591Photocell(bus, sleep=lambda s: None)
    chip.set_voltage(0, 1.65)
    first = cell.read()
    bus.nack_next(2)
    assert not cell.read().stale
    bus.stick()
    stale = cell.read()
    assert stale.stale and stale.level == first.level
