"""InvenSense MPU-6050 (and register-compatible clones): accelerations, rotation rates, temperature.

One 14-byte burst read from ACCEL_XOUT_H gives a consistent sample (the chip latches the
data registers during a burst); words are signed 16-bit big-endian, so smbus2's
little-endian read_word_data is never used. Values come out in the chip's own axes.
"""

from __future__ import annotations

import contextlib
import math
import struct
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum
from functools import partial
from typing import TypeVar

from firmware.hal.buses import DeviceError, SMBusLike
from firmware.hal.i2c_retry import DEFAULT_RETRY, Reading, RetryPolicy, StaleGuard, with_retries
from firmware.hal.pins import MPU6050_ADDRESS

Vec3 = tuple[float, float, float]
T = TypeVar("T")

# Registers (datasheet names).
SMPLRT_DIV = 0x19
CONFIG = 0x1A
GYRO_CONFIG = 0x1B
ACCEL_CONFIG = 0x1C
ACCEL_XOUT_H = 0x3B
TEMP_OUT_H = 0x41
GYRO_XOUT_H = 0x43
PWR_MGMT_1 = 0x6B
WHO_AM_I = 0x75

# PWR_MGMT_1 bits.
DEVICE_RESET = 0x80
SLEEP = 0x40
CLKSEL_PLL_XGYRO = 0x01  # PLL with the X gyro as reference: steadier than the 8 MHz RC
FS_SEL_SHIFT = 3  # full-scale bits 4:3 of GYRO_CONFIG and ACCEL_CONFIG

SAMPLE_BYTES = 14
_SAMPLE_WORDS = struct.Struct(">7h")  # seven signed 16-bit big-endian words
RESET_WAIT_S = 0.1
STANDARD_GRAVITY = 9.80665


class AccelRange(Enum):
    """Accelerometer full scale (AFS_SEL)."""

    G2 = 0
    G4 = 1
    G8 = 2
    G16 = 3

    @property
    def full_scale_g(self) -> float:
        """The range's limit in g."""
        return float(2 << self.value)

    @property
    def lsb_per_g(self) -> float:
        """Raw counts per g (16384 at +-2 g)."""
        return float(16384 >> self.value)


class GyroRange(Enum):
    """Gyroscope full scale (FS_SEL)."""

    DPS250 = 0
    DPS500 = 1
    DPS1000 = 2
    DPS2000 = 3

    @property
    def full_scale_dps(self) -> float:
        """The range's limit in degrees per second."""
        return float(250 << self.value)

    @property
    def lsb_per_dps(self) -> float:
        """Raw counts per deg/s (datasheet: 131, 65.5, 32.8, 16.4)."""
        return (131.0, 65.5, 32.8, 16.4)[self.value]


@dataclass(frozen=True)
class ImuChip:
    """A chip that answers like an MPU-6050, told apart by WHO_AM_I; temperatures differ."""

    name: str
    who_am_i: int
    temp_lsb_per_c: float
    temp_offset_c: float  # temperature at raw 0


MPU6050_CHIP = ImuChip("MPU-6050", 0x68, 340.0, 36.53)
# Clones and successors sold on "MPU-6050" boards, with WHO_AM_I values reported by users
# (Adafruit_MPU6050 #47, Klipper #5871, kriswiner/MPU9250 #47, ElectronicCats/mpu6050 #21)
# and listed in Betaflight's MPU drivers; their data registers are MPU-6050 compatible.
KNOWN_CHIPS = (
    MPU6050_CHIP,
    ImuChip("MPU-6500", 0x70, 333.87, 21.0),
    ImuChip("MPU-9250", 0x71, 333.87, 21.0),
    ImuChip("MPU-9255", 0x73, 333.87, 21.0),
    ImuChip("ICM-20689", 0x98, 326.8, 25.0),
)


def chip_for(who_am_i: int) -> ImuChip | None:
    """The chip that reports this WHO_AM_I value, if it is one we know."""
    return next((chip for chip in KNOWN_CHIPS if chip.who_am_i == who_am_i), None)


@dataclass(frozen=True)
class ImuSample:
    """One IMU sample in SI units (chip axes)."""

    acceleration: Vec3  # m/s^2
    rotation_rate: Vec3  # rad/s
    temperature_c: float


AT_REST = ImuSample((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)


def _words(block: Sequence[int], chip: ImuChip) -> tuple[int, ...]:
    if len(block) != SAMPLE_BYTES:
        raise ValueError(f"{chip.name}: expected {SAMPLE_BYTES} bytes, got {len(block)}")
    return _SAMPLE_WORDS.unpack(bytes(block))


def _scales(accel: AccelRange, gyro: GyroRange) -> tuple[float, float]:
    """(m/s^2, rad/s) per raw count."""
    return STANDARD_GRAVITY / accel.lsb_per_g, math.radians(1.0) / gyro.lsb_per_dps


def _sample(
    words: tuple[int, ...], scales: tuple[float, float], chip: ImuChip, bias: Vec3
) -> ImuSample:
    ax, ay, az, temp, gx, gy, gz = words
    per_ms2, per_rad_s = scales
    bx, by, bz = bias
    return ImuSample(
        acceleration=(ax * per_ms2, ay * per_ms2, az * per_ms2),
        rotation_rate=(gx * per_rad_s - bx, gy * per_rad_s - by, gz * per_rad_s - bz),
        temperature_c=temp / chip.temp_lsb_per_c + chip.temp_offset_c,
    )


def decode_sample(
    block: Sequence[int],
    accel: AccelRange,
    gyro: GyroRange,
    chip: ImuChip = MPU6050_CHIP,
    gyro_bias_rad_s: Vec3 = (0.0, 0.0, 0.0),
) -> ImuSample:
    """SI values of the 14 bytes read from ACCEL_XOUT_H (the gyro bias subtracted)."""
    return _sample(_words(block, chip), _scales(accel, gyro), chip, gyro_bias_rad_s)


def encode_sample(
    sample: ImuSample, accel: AccelRange, gyro: GyroRange, chip: ImuChip = MPU6050_CHIP
) -> list[int]:
    """The 14 register bytes a chip would show for a sample (saturating, like the chip)."""
    per_ms2 = accel.lsb_per_g / STANDARD_GRAVITY
    per_rad_s = gyro.lsb_per_dps / math.radians(1.0)
    temp = (sample.temperature_c - chip.temp_offset_c) * chip.temp_lsb_per_c
    words = [
        *(a * per_ms2 for a in sample.acceleration),
        temp,
        *(w * per_rad_s for w in sample.rotation_rate),
    ]
    saturated = [min(max(round(word), -0x8000), 0x7FFF) for word in words]
    return list(_SAMPLE_WORDS.pack(*saturated))


@dataclass(frozen=True)
class GyroBias:
    """The gyro's zero-rate offset measured at rest, and how much the samples scattered."""

    bias_rad_s: Vec3
    std_rad_s: Vec3
    samples: int


class MPU6050:
    """An MPU-6050 on an I2C bus: `setup()` once, then `read()` each tick (never raises)."""

    def __init__(
        self,
        bus: SMBusLike,
        address: int = MPU6050_ADDRESS,
        accel_range: AccelRange = AccelRange.G4,
        gyro_range: GyroRange = GyroRange.DPS500,
        dlpf: int = 3,
        sample_rate_hz: float = 200.0,
        gyro_bias_rad_s: Vec3 = (0.0, 0.0, 0.0),
        policy: RetryPolicy = DEFAULT_RETRY,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        where = f"MPU-6050 at 0x{address:02x}"
        if not 0 <= dlpf <= 6:
            raise ValueError(f"{where}: dlpf must be 0..6 (DLPF_CFG), got {dlpf}")
        # The gyro output rate is 8 kHz with the filter off (0) and 1 kHz with it on.
        base_hz = 8000.0 if dlpf == 0 else 1000.0
        divider = round(base_hz / sample_rate_hz) - 1 if sample_rate_hz > 0 else -1
        if not 0 <= divider <= 255:
            raise ValueError(f"{where}: sample_rate_hz {sample_rate_hz} is not reachable")
        self.bus = bus
        self.address = address
        self.accel_range = accel_range
        self.gyro_range = gyro_range
        self.dlpf = dlpf
        self.sample_rate_divider = divider
        self.gyro_bias_rad_s = gyro_bias_rad_s
        self.chip = MPU6050_CHIP
        self._policy = policy
        self._sleep = sleep
        self._guard = StaleGuard(AT_REST, policy, sleep)
        self._scale_key = (accel_range, gyro_range)
        self._scale = _scales(accel_range, gyro_range)

    def _retried(self, transaction: Callable[[], T]) -> T:
        return with_retries(transaction, self._policy, self._sleep)

    def setup(self) -> ImuChip:
        """Check WHO_AM_I, reset, wake on the PLL clock and set filter and ranges."""
        where = f"IMU at 0x{self.address:02x}"
        bus, address = self.bus, self.address
        try:
            who_am_i = self._retried(lambda: bus.read_byte_data(address, WHO_AM_I))
            chip = chip_for(who_am_i)
            if chip is None:
                known = ", ".join(f"0x{c.who_am_i:02x} ({c.name})" for c in KNOWN_CHIPS)
                raise DeviceError(
                    f"{where}: WHO_AM_I is 0x{who_am_i:02x}, expected one of {known}: "
                    "another chip at this address, or not an MPU-6050 compatible IMU"
                )
            self._retried(lambda: bus.write_byte_data(address, PWR_MGMT_1, DEVICE_RESET))
            self._sleep(RESET_WAIT_S)
            writes = (
                (PWR_MGMT_1, CLKSEL_PLL_XGYRO),
                (SMPLRT_DIV, self.sample_rate_divider),
                (CONFIG, self.dlpf),
                (GYRO_CONFIG, self.gyro_range.value << FS_SEL_SHIFT),
                (ACCEL_CONFIG, self.accel_range.value << FS_SEL_SHIFT),
            )
            for register, value in writes:
                self._retried(partial(bus.write_byte_data, address, register, value))
            for register, value in writes:
                read = self._retried(partial(bus.read_byte_data, address, register))
                if read != value:
                    raise DeviceError(
                        f"{chip.name} at 0x{address:02x}: register 0x{register:02x} reads "
                        f"0x{read:02x} after writing 0x{value:02x}"
                    )
        except OSError as error:
            raise DeviceError(
                f"{where} does not answer ({error}): check wiring and address"
            ) from error
        self.chip = chip
        return chip

    def read_raw(self) -> ImuSample:
        """One sample without the gyro bias removed; raises OSError like the bus."""
        block = self.bus.read_i2c_block_data(self.address, ACCEL_XOUT_H, SAMPLE_BYTES)
        return decode_sample(block, self.accel_range, self.gyro_range, self.chip)

    def _corrected(self) -> ImuSample:
        block = self.bus.read_i2c_block_data(self.address, ACCEL_XOUT_H, SAMPLE_BYTES)
        key = (self.accel_range, self.gyro_range)
        if key != self._scale_key:  # the ranges stay put after setup: compute them once
            self._scale_key, self._scale = key, _scales(*key)
        return _sample(_words(block, self.chip), self._scale, self.chip, self.gyro_bias_rad_s)

    def read(self) -> Reading[ImuSample]:
        """The current sample, gyro bias removed; the last good one marked stale on bus faults."""
        return self._guard.read(self._corrected)

    def calibrate_gyro(self, samples: int = 200, interval_s: float = 0.005) -> GyroBias:
        """Measure the gyro bias with the robot at rest (averaging samples) and use it."""
        if samples < 2:
            raise ValueError(f"calibrate_gyro: samples must be >= 2, got {samples}")
        rates: list[Vec3] = []
        for _ in range(samples):
            with contextlib.suppress(OSError):
                rates.append(with_retries(self.read_raw, self._policy, self._sleep).rotation_rate)
            self._sleep(interval_s)
        if len(rates) < max(2, samples // 2):
            raise DeviceError(
                f"{self.chip.name} at 0x{self.address:02x}: only {len(rates)} of {samples} "
                "calibration reads succeeded"
            )
        n = len(rates)
        mean = tuple(sum(r[axis] for r in rates) / n for axis in range(3))
        std = tuple(
            math.sqrt(sum((r[axis] - mean[axis]) ** 2 for r in rates) / (n - 1))
            for axis in range(3)
        )
        bias = GyroBias((mean[0], mean[1], mean[2]), (std[0], std[1], std[2]), n)
        self.gyro_bias_rad_s = bias.bias_rad_s
        return bias
