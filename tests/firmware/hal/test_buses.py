from __future__ import annotations

import socket

import pytest

from firmware.hal.buses import (
    BusOpenError,
    PigpioLike,
    SMBusLike,
    i2c_scan,
    open_pigpio,
    open_smbus,
)
from firmware.hal.i2c_retry import EREMOTEIO, ETIMEDOUT
from firmware.hal.mock.chips import MockBH1750, MockMPU6050, MockPCA9685, MockPCF8591
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.pi import MockPi, MockPigpioError
from firmware.hal.mock.smbus import MockSMBus
from firmware.hal.pins import PinMap, RgbPins, pin_problems


def full_bus() -> MockSMBus:
    return MockSMBus([MockPCA9685(), MockMPU6050(), MockBH1750(), MockPCF8591()])


def test_mocks_are_buses() -> None:
    bus: SMBusLike = full_bus()
    pi: PigpioLike = MockPi()
    assert pi.connected
    bus.close()


def test_scan_finds_exactly_the_attached_chips() -> None:
    assert i2c_scan(full_bus()) == [0x23, 0x40, 0x48, 0x68]
    assert i2c_scan(MockSMBus()) == []


def test_absent_address_nacks_like_a_real_bus() -> None:
    with pytest.raises(OSError) as caught:
        MockSMBus().read_byte_data(0x68, 0x75)
    assert caught.value.errno == EREMOTEIO


def test_stuck_bus_times_out_until_released() -> None:
    bus = full_bus()
    bus.stick()
    for _ in range(3):
        with pytest.raises(OSError) as caught:
            bus.read_byte_data(0x68, 0x75)
        assert caught.value.errno == ETIMEDOUT
    bus.unstick()
    assert bus.read_byte_data(0x68, 0x75) == 0x68


def test_nack_next_counts_down_per_address() -> None:
    bus = full_bus()
    bus.nack_next(2, address=0x68)
    assert bus.read_byte(0x40) is not None  # other chips unaffected
    for _ in range(2):
        with pytest.raises(OSError):
            bus.read_byte_data(0x68, 0x75)
    assert bus.read_byte_data(0x68, 0x75) == 0x68


def test_nack_probability_is_seeded() -> None:
    def failures(seed: int) -> list[bool]:
        bus = MockSMBus([MockMPU6050()], rng=seed)
        bus.nack_with_probability(0.3)
        out = []
        for _ in range(200):
            try:
                bus.read_byte_data(0x68, 0x75)
                out.append(False)
            except OSError:
                out.append(True)
        return out

    first = failures(7)
    assert first == failures(7)
    assert 30 < sum(first) < 90


def test_block_length_limit_and_closed_bus() -> None:
    bus = full_bus()
    with pytest.raises(ValueError, match="over 32"):
        bus.read_i2c_block_data(0x68, 0x3B, 33)
    bus.close()
    with pytest.raises(OSError):
        bus.read_byte(0x68)


def test_transactions_are_logged_with_clock_time() -> None:
    clock = ManualClock(3.0)
    bus = MockSMBus([MockPCA9685()], clock=clock)
    bus.write_byte_data(0x40, 0x00, 0x31)
    (entry,) = bus.log
    assert (entry.op, entry.address, entry.register, entry.data, entry.time) == (
        "write_byte_data",
        0x40,
        0x00,
        (0x31,),
        3.0,
    )


def test_without_a_log_the_mocks_record_nothing_and_answer_the_same() -> None:
    logged, quiet = MockSMBus([MockPCA9685()]), MockSMBus([MockPCA9685()], log=False)
    for bus in (logged, quiet):
        bus.write_i2c_block_data(0x40, 0x06, [1, 2, 3, 4])
    assert len(logged.log) == 1 and quiet.log == []
    assert quiet.read_i2c_block_data(0x40, 0x06, 4) == logged.read_i2c_block_data(0x40, 0x06, 4)
    pi = MockPi(log=False)
    pi.set_servo_pulsewidth(17, 1500)
    pi.write(4, 1)
    assert pi.pulses == [] and pi.writes == []
    assert pi.pulse_us(17) == 1500 and pi.levels[4] == 1


def test_mock_pi_checks_like_pigpio_and_records() -> None:
    clock = ManualClock()
    pi = MockPi(clock=clock)
    pi.set_servo_pulsewidth(17, 1500)
    clock.advance(0.02)
    pi.set_servo_pulsewidth(17, 0)
    assert [(p.pulse_us, p.time) for p in pi.pulses_on(17)] == [(1500, 0.0), (0, 0.02)]
    with pytest.raises(MockPigpioError):
        pi.set_servo_pulsewidth(17, 2600)
    with pytest.raises(MockPigpioError):
        pi.set_servo_pulsewidth(40, 1500)
    with pytest.raises(MockPigpioError):
        pi.get_servo_pulsewidth(17)
    pi.set_servo_pulsewidth(18, 1200)
    pi.write(18, 1)  # a level write ends servo pulses, as in pigpio
    assert pi.pulse_us(18) == 0
    pi.stop()
    with pytest.raises(MockPigpioError):
        pi.write(4, 0)


def test_open_pigpio_without_daemon_is_a_clear_error() -> None:
    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(BusOpenError, match="pigpiod"):
        open_pigpio("127.0.0.1", port)


def test_open_smbus_without_device_is_a_clear_error() -> None:
    with pytest.raises(BusOpenError, match="/dev/i2c-97"):
        open_smbus(97)


def test_default_pin_map_is_the_2016_robot() -> None:
    pins = PinMap()
    assert pins.servo_gpios == (17, 18, 27, 22, 23, 24, 10, 9, 25)
    assert pins.status_led == RgbPins(15, 14, 4, active_low=True)
    assert (pins.pca9685_address, pins.mpu6050_address) == (0x40, 0x68)
    assert (pins.bh1750_address, pins.pcf8591_address, pins.i2c_bus) == (0x23, 0x48, 1)
    assert pin_problems(pins) == []


def test_pin_map_clashes_are_named() -> None:
    with pytest.raises(ValueError, match=r"GPIOs used twice: \[15\]"):
        PinMap(servo_gpios=(15, 17))
    with pytest.raises(ValueError, match="GPIO 2 is an I2C-1 pin"):
        PinMap(servo_gpios=(2,))
    with pytest.raises(ValueError, match="0x40"):
        PinMap(mpu6050_address=0x40)
