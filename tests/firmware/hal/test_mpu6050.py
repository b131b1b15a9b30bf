from __future__ import annotations

import math

import pytest

from firmware.hal import mpu6050 as mpu
from firmware.hal.buses import DeviceError
from firmware.hal.mock.chips import MockMPU6050
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.smbus import MockSMBus

G = mpu.STANDARD_GRAVITY


def rig(**chip_options: float) -> tuple[MockSMBus, MockMPU6050, mpu.MPU6050]:
    clock = ManualClock()
    chip = MockMPU6050(**chip_options)  # type: ignore[arg-type]
    bus = MockSMBus([chip], clock=clock)
    return bus, chip, mpu.MPU6050(bus, sleep=clock.sleep)


def test_known_bytes_decode_to_si_including_negatives() -> None:
    block = [
        0x40, 0x00,  # ax = 16384 -> 1 g at +-2 g
        0xC0, 0x00,  # ay = -16384 -> -1 g
        0xFF, 0xFF,  # az = -1 count
        0xF2, 0x48,  # temp = -3512 -> 36.53 - 10.33 C
        0x00, 0x83,  # gx = 131 -> 1 deg/s at 250 dps
        0xFF, 0x7D,  # gy = -131
        0x80, 0x00,  # gz = -32768 (most negative)
    ]  # fmt: skip
    sample = mpu.decode_sample(block, mpu.AccelRange.G2, mpu.GyroRange.DPS250)
    assert sample.acceleration == pytest.approx((G, -G, -G / 16384))
    assert sample.temperature_c == pytest.approx(-3512 / 340 + 36.53)
    one = math.radians(1.0)
    assert sample.rotation_rate == pytest.approx((one, -one, -32768 / 131 * one))


@pytest.mark.parametrize("accel", list(mpu.AccelRange))
@pytest.mark.parametrize("gyro", list(mpu.GyroRange))
def test_driver_reads_what_the_chip_senses_in_every_range(
    accel: mpu.AccelRange, gyro: mpu.GyroRange
) -> None:
    clock = ManualClock()
    chip = MockMPU6050()
    bus = MockSMBus([chip], clock=clock)
    driver = mpu.MPU6050(bus, accel_range=accel, gyro_range=gyro, sleep=clock.sleep)
    driver.setup()
    chip.set_motion((1.5, -3.0, 9.0), (0.4, -1.2, 2.0), temperature_c=31.0)
    reading = driver.read()
    assert not reading.stale
    lsb_ms2 = G / accel.lsb_per_g
    lsb_rad = math.radians(1.0) / gyro.lsb_per_dps
    assert reading.value.acceleration == pytest.approx((1.5, -3.0, 9.0), abs=lsb_ms2)
    assert reading.value.rotation_rate == pytest.approx((0.4, -1.2, 2.0), abs=lsb_rad)
    assert reading.value.temperature_c == pytest.approx(31.0, abs=0.01)


def test_out_of_range_values_saturate_like_the_chip() -> None:
    _, chip, driver = rig()
    driver.setup()  # +-4 g
    chip.set_motion(acceleration=(100.0, -100.0, 0.0))
    ax, ay, _ = driver.read().value.acceleration
    assert ax == pytest.approx(4 * G, rel=1e-3) and ay == pytest.approx(-4 * G, rel=1e-3)


def test_setup_wakes_on_the_pll_and_uses_one_block_read() -> None:
    bus, chip, driver = rig()
    assert chip.asleep
    driver.setup()
    assert chip.registers[mpu.PWR_MGMT_1] == mpu.CLKSEL_PLL_XGYRO
    assert chip.registers[mpu.CONFIG] == 3
    assert chip.registers[mpu.SMPLRT_DIV] == 4  # 1 kHz / (1 + 4) = 200 Hz
    bus.log.clear()
    driver.read()
    (read,) = bus.log
    assert (read.op, read.register, len(read.data)) == ("read_i2c_block_data", 0x3B, 14)


def test_a_sleeping_chip_reads_zeros() -> None:
    # Without the wake-up the data registers never change: a forgotten setup is visible.
    _, _, driver = rig()
    assert driver.read().value.acceleration == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("who_am_i", "name"), [(0x70, "MPU-6500"), (0x71, "MPU-9250"), (0x98, "ICM-20689")]
)
def test_clones_are_accepted_with_their_temperature_scale(who_am_i: int, name: str) -> None:
    _, chip, driver = rig(who_am_i=who_am_i)
    assert driver.setup().name == name
    chip.set_motion(temperature_c=40.0)
    assert driver.read().value.temperature_c == pytest.approx(40.0, abs=0.01)


def test_unknown_chip_is_rejected_with_a_clear_error() -> None:
    _, _, driver = rig(who_am_i=0x12)
    with pytest.raises(DeviceError, match=r"WHO_AM_I is 0x12, expected one of 0x68 \(MPU-6050\)"):
        driver.setup()


def test_missing_chip_is_a_clear_error() -> None:
    driver = mpu.MPU6050(MockSMBus(), sleep=lambda s: None)
    with pytest.raises(DeviceError, match="at 0x68 does not answer"):
        driver.setup()


def test_gyro_calibration_removes_a_constant_offset() -> None:
    _, chip, driver = rig(gyro_noise_std=0.002, rng=5)
    driver.setup()
    offset = (0.03, -0.05, 0.012)
    chip.set_motion(rotation_rate=offset)
    bias = driver.calibrate_gyro(samples=100)
    assert bias.samples == 100
    assert bias.bias_rad_s == pytest.approx(offset, abs=1e-3)
    assert all(0.0 < s < 0.01 for s in bias.std_rad_s)
    assert driver.read().value.rotation_rate == pytest.approx((0.0, 0.0, 0.0), abs=0.01)
    chip.set_motion(rotation_rate=(offset[0] + 1.0, offset[1], offset[2]))
    assert driver.read().value.rotation_rate[0] == pytest.approx(1.0, abs=0.01)


def test_noise_is_seeded() -> None:
    def samples(seed: int) -> list[tuple[float, float, float]]:
        _, _, driver = rig(accel_noise_std=0.1, rng=seed)
        driver.setup()
        return [driver.read().value.acceleration for _ in range(5)]

    assert samples(1) == samples(1)
    assert samples(1) != samples(2)


def test_nack_bursts_are_retried_and_a_stuck_bus_gives_stale_readings() -> None:
    bus, chip, driver = rig()
    driver.setup()
    chip.set_motion(acceleration=(0.0, 0.0, G))
    bus.nack_next(2)
    fresh = driver.read()
    assert not fresh.stale and fresh.value.acceleration[2] == pytest.approx(G, abs=0.01)
    bus.stick()
    chip.set_motion(acceleration=(0.0, 0.0, -G))
    for n in range(1, 4):
        stale = driver.read()  # never raises
        assert stale.stale and stale.failures == n
        assert stale.value == fresh.value
    bus.unstick()
    assert driver.read().value.acceleration[2] == pytest.approx(-G, abs=0.01)
