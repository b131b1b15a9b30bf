"""The twin's buses: the firmware's MockPi and MockSMBus, without logs, over chips fed by physics.

The I2C chips are the firmware's own register-level emulations (firmware.hal.mock.chips:
PCA9685, MPU-6050, BH1750, PCF8591), so register semantics live in one place; here they are
fed from the physics each tick (`TwinChips.sense`) and read back for the servo pulses
(`TwinChips.servo_targets`). The buses keep no transaction logs (a long run would grow them
without bound) and no fault is injected.

MPU-6050: the accelerometer reads the specific force at the core's centre, a - g, where a is
the finite difference of the centre's velocity over the last control tick (so at rest it
reads +1 g on the core's z), and the gyro the core's angular velocity, both in the chip's
frame = the core's frame; the chip scales them by its range registers (encode_sample).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from firmware.config import RobotConfig
from firmware.hal import mpu6050 as mpu
from firmware.hal import pca9685 as pca
from firmware.hal.light import PCF8591_AUTO_INCREMENT, PCF8591_CHANNEL_MASK
from firmware.hal.mock.chips import MockBH1750, MockMPU6050, MockPCA9685, MockPCF8591
from firmware.hal.mock.pi import MockPi
from firmware.hal.mock.smbus import EmulatedChip, MockSMBus
from firmware.hal.pins import PCA9685_ADDRESS

FloatArray = NDArray[np.float64]
Vec3 = tuple[float, float, float]
_SAMPLE_WORDS = struct.Struct(">7h")  # the MPU-6050's seven signed big-endian words
PCF8591_REFERENCE_V = 3.3


class TwinMPU6050(MockMPU6050):
    """The firmware's MPU-6050 emulation, encoding a sample only when motion or ranges change.

    The bytes are `mpu6050.encode_sample`'s (same arithmetic), with the range factors and the
    temperature word worked out once per range setting instead of once per sample.
    """

    _scale_key: tuple[int, int, float] | None = None
    _factors: tuple[float, float, int] = (0.0, 0.0, 0)
    _motion: tuple[Vec3, Vec3] | None = None

    def _latch(self) -> None:
        if self.asleep:
            return
        registers = self.registers
        scale_key = (registers[mpu.ACCEL_CONFIG], registers[mpu.GYRO_CONFIG], self.temperature_c)
        motion = (self.acceleration, self.rotation_rate)
        if scale_key != self._scale_key:
            accel = mpu.AccelRange((scale_key[0] >> mpu.FS_SEL_SHIFT) & 3)
            gyro = mpu.GyroRange((scale_key[1] >> mpu.FS_SEL_SHIFT) & 3)
            temp = (self.temperature_c - self.chip.temp_offset_c) * self.chip.temp_lsb_per_c
            self._factors = (
                accel.lsb_per_g / mpu.STANDARD_GRAVITY,
                gyro.lsb_per_dps / math.radians(1.0),
                min(max(round(temp), -0x8000), 0x7FFF),
            )
            self._scale_key = scale_key
        elif motion == self._motion:
            return
        self._motion = motion
        per_ms2, per_rad_s, temp_word = self._factors
        (ax, ay, az), (wx, wy, wz) = motion
        raw = (
            round(ax * per_ms2),
            round(ay * per_ms2),
            round(az * per_ms2),
            temp_word,
            round(wx * per_rad_s),
            round(wy * per_rad_s),
            round(wz * per_rad_s),
        )
        try:
            packed = _SAMPLE_WORDS.pack(*raw)
        except struct.error:  # past full scale: saturate like the chip
            packed = _SAMPLE_WORDS.pack(*(min(max(w, -0x8000), 0x7FFF) for w in raw))
        self._latched = list(packed)

    def i2c_read(self, length: int, now: float) -> list[int]:
        """The driver's 14-byte burst from ACCEL_XOUT_H straight from the latch."""
        if self._pointer == mpu.ACCEL_XOUT_H and length == mpu.SAMPLE_BYTES:
            self._latch()
            self._pointer = (self._pointer + length) & 0xFF
            return list(self._latched)
        return super().i2c_read(length, now)

    def read_block(self, register: int, length: int) -> list[int]:
        """A register write then a read in one call (what `read_i2c_block_data` does)."""
        self._pointer = register
        return self.i2c_read(length, 0.0)  # the chip keeps no time


class TwinPCF8591(MockPCF8591):
    """The firmware's PCF8591 emulation without noise draws (the twin's light is exact).

    The code of the selected input's voltage is converted once per voltage, not per byte.
    """

    _converted: tuple[float, int] | None = None  # (volts, code) of the last conversion

    def i2c_read(self, length: int, now: float) -> list[int]:
        """Each byte sent is the previous conversion; a new one is made as it goes out."""
        if self.voltage_noise_std > 0.0 or self.control & PCF8591_AUTO_INCREMENT:
            return super().i2c_read(length, now)
        if length <= 0:
            return []
        volts = self.voltages[self.control & PCF8591_CHANNEL_MASK]
        converted = self._converted
        if converted is None or converted[0] != volts:
            converted = self._converted = (volts, self.code_of(volts))
        out = [self._previous] + [converted[1]] * (length - 1)
        self._previous = converted[1]
        return out


class TwinPCA9685(MockPCA9685):
    """The firmware's PCA9685 emulation, tracking which channels changed since the last decode.

    Reading the pulses back each tick then costs nothing for servos that hold; a block write
    over several channels (the driver's auto-increment path) marks all of them.
    """

    def __init__(self, address: int = PCA9685_ADDRESS) -> None:
        super().__init__(address)
        self.changed: set[int] | None = None  # None: every channel may have changed

    def i2c_write(self, data: Sequence[int], now: float) -> None:
        """Write as the chip does; note the channels an LEDn write touched."""
        span = self.led_span(data)
        super().i2c_write(data, now)
        if span is None:
            self.changed = None
        elif self.changed is not None:
            self.changed.update(span)

    def write_block(self, register: int, data: Sequence[int], clock: Callable[[], float]) -> None:
        """A register byte and data (`write_i2c_block_data`): LEDn runs go in one slice.

        Those do not depend on the time; other writes (MODE1...) are made at `clock()`.
        """
        offset = register - pca.LED0_ON_L
        end = offset + len(data)
        if offset < 0 or end > 4 * pca.CHANNELS or not self.registers[pca.MODE1] & pca.MODE1_AI:
            self.i2c_write([register, *data], clock())
            return
        self.registers[register : register + len(data)] = data
        self._pointer = (register + len(data)) & 0xFF
        if self.changed is not None:
            self.changed.update(range(offset // 4, (end + 3) // 4))


class TwinPi(MockPi):
    """The firmware's MockPi keeping no records (a long run would grow them without bound)."""

    def __init__(self) -> None:
        super().__init__(log=False)


class TwinSMBus(MockSMBus):
    """The firmware's MockSMBus over the twin's chips, keeping no transaction log.

    The twin's MPU-6050 and PCA9685 answer the per-tick block transfers in one call
    (`read_block`, `write_block`: MockSMBus's fast path for such chips).
    """

    def __init__(self, chips: Sequence[EmulatedChip], clock: Callable[[], float]) -> None:
        super().__init__(chips, clock, log=False)


class TwinChips:
    """The chips of one robot's config, and how physics feeds them and servos read them."""

    def __init__(
        self,
        config: RobotConfig,
        control_period_s: float,
        gravity_m_s2: float,
        rng: np.random.Generator,
        imu_noise: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        hw = config.hardware
        self.config = config
        self.period = control_period_s
        self.gravity = (0.0, 0.0, gravity_m_s2)
        self.pca: TwinPCA9685 | None = None
        self.imu: TwinMPU6050 | None = None
        self.bh1750: MockBH1750 | None = None
        self.pcf8591: TwinPCF8591 | None = None
        chips: list[EmulatedChip] = []
        if hw.servo_backend == "pca9685":
            self.pca = TwinPCA9685(hw.pca9685_address)
            chips.append(self.pca)
        if hw.imu == "mpu6050":
            self.imu = TwinMPU6050(hw.imu_address)
            chips.append(self.imu)
        if hw.light == "bh1750":
            self.bh1750 = MockBH1750(hw.light_address, rng=rng)
            chips.append(self.bh1750)
        elif hw.light == "pcf8591":
            self.pcf8591 = TwinPCF8591(hw.light_address, reference_v=PCF8591_REFERENCE_V)
            chips.append(self.pcf8591)
        self.chip_list = chips
        self._channels = [s.calibration.channel for s in hw.servos]
        self._bases = [pca.LED0_ON_L + 4 * channel for channel in self._channels]
        self._servos_on: dict[int, list[int]] = {}  # channel -> the servos it drives
        for i, channel in enumerate(self._channels):
            self._servos_on.setdefault(channel, []).append(i)
        self._calibrations = hw.calibrations
        # Per servo: its channel's four LEDn register bytes -> the angle they command.
        self._decoded: list[dict[tuple[int, ...], float | None]] = [{} for _ in self._channels]
        self._previous_velocity: tuple[float, float, float] | None = None
        self._rng = rng
        self._noise = imu_noise
        self._targets: list[float | None] = [None] * len(self._channels)

    def sense(
        self,
        rotation: Sequence[float] | FloatArray,
        velocity: Sequence[float] | FloatArray,
        angular: Sequence[float] | FloatArray,
        light_level: float | None,
    ) -> None:
        """Load this tick's physics into the chips (core rotation, centre velocity, light).

        `rotation` is the core's 3x3 rotation (columns = core axes), as an array or its nine
        entries row by row; the vectors are in the world frame.
        """
        if self.imu is not None:
            m = rotation.ravel().tolist() if isinstance(rotation, np.ndarray) else rotation
            vx, vy, vz = velocity
            px, py, pz = self._previous_velocity or (vx, vy, vz)
            self._previous_velocity = (float(vx), float(vy), float(vz))
            period, (gx, gy, gz) = self.period, self.gravity
            ax, ay, az = (vx - px) / period + gx, (vy - py) / period + gy, (vz - pz) / period + gz
            wx, wy, wz = angular
            # Into the core's frame: the transpose of the rotation.
            a = [
                m[0] * ax + m[3] * ay + m[6] * az,
                m[1] * ax + m[4] * ay + m[7] * az,
                m[2] * ax + m[5] * ay + m[8] * az,
            ]
            w = [
                m[0] * wx + m[3] * wy + m[6] * wz,
                m[1] * wx + m[4] * wy + m[7] * wz,
                m[2] * wx + m[5] * wy + m[8] * wz,
            ]
            accel_std, gyro_std = self._noise
            if accel_std > 0.0:
                a = [v + n for v, n in zip(a, self._rng.normal(0.0, accel_std, 3), strict=True)]
            if gyro_std > 0.0:
                w = [v + n for v, n in zip(w, self._rng.normal(0.0, gyro_std, 3), strict=True)]
            self.imu.acceleration = (float(a[0]), float(a[1]), float(a[2]))
            self.imu.rotation_rate = (float(w[0]), float(w[1]), float(w[2]))
        if light_level is not None:
            if self.bh1750 is not None:
                self.bh1750.lux = light_level * self.config.hardware.bh1750_full_scale_lux
            elif self.pcf8591 is not None:
                # The hat's photocell pulls the input low in light (PCF8591Photocell, inverted).
                volts = (1.0 - light_level) * PCF8591_REFERENCE_V
                self.pcf8591.set_voltage(self.config.hardware.pcf8591_channel, volts)

    @property
    def wants_light(self) -> bool:
        """Whether the robot has a light sensor to feed."""
        return self.bh1750 is not None or self.pcf8591 is not None

    def servo_targets(self, pi: TwinPi) -> list[float | None]:
        """Each servo's commanded angle (rad) from the pulses it receives; None when limp."""
        chip = self.pca
        if chip is None:
            for i, (channel, calibration) in enumerate(
                zip(self._channels, self._calibrations, strict=True)
            ):
                width = pi.pulse_us(channel)
                self._targets[i] = calibration.angle_rad(float(width)) if width else None
            return list(self._targets)
        changed = chip.changed
        servos: Iterable[int]
        if changed is None:
            # A write outside the LEDn registers (MODE1, PRE_SCALE...) may change every
            # channel's decoding: forget the remembered angles.
            self._decoded = [{} for _ in self._channels]
            servos = range(len(self._channels))
            chip.changed = set()
        else:
            servos = [i for channel in changed for i in self._servos_on.get(channel, ())]
            changed.clear()
        registers, targets, bases = chip.registers, self._targets, self._bases
        for i in servos:
            base = bases[i]
            key = tuple(registers[base : base + 4])
            try:
                targets[i] = self._decoded[i][key]
            except KeyError:
                pulse = chip.pulse_us(self._channels[i])
                angle = None if pulse is None else self._calibrations[i].angle_rad(pulse)
                self._decoded[i][key] = targets[i] = angle
        return list(targets)
