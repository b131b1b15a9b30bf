"""Register-level emulations of the robot's I2C chips, to host on a MockSMBus (or the twin).

The chips keep their datasheet behaviour where drivers could get it wrong: the MPU-6050
sleeps after power-up and scales by its range registers; the BH1750 measures only when
powered and in a mode, and its result appears after the measurement time; the PCF8591
returns the previous conversion; the PCA9685 takes PRE_SCALE only while asleep,
auto-increments only with MODE1.AI, and needs a RESTART to resume after sleep.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from firmware.hal import mpu6050 as mpu
from firmware.hal import pca9685 as pca
from firmware.hal.light import (
    BH1750_COUNTS_PER_LUX,
    BH1750_POWER_DOWN,
    BH1750_POWER_ON,
    BH1750_RESET,
    PCF8591_AUTO_INCREMENT,
    PCF8591_CHANNEL_MASK,
)
from firmware.hal.pins import BH1750_ADDRESS, MPU6050_ADDRESS, PCA9685_ADDRESS, PCF8591_ADDRESS

Vec3 = tuple[float, float, float]


def _generator(rng: np.random.Generator | int | None) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


class MockMPU6050:
    """An MPU-6050 (or a clone, by WHO_AM_I) whose motion is set in SI units."""

    def __init__(
        self,
        address: int = MPU6050_ADDRESS,
        who_am_i: int = mpu.MPU6050_CHIP.who_am_i,
        accel_noise_std: float = 0.0,  # m/s^2
        gyro_noise_std: float = 0.0,  # rad/s
        rng: np.random.Generator | int | None = 0,
    ) -> None:
        self._address = address
        self.who_am_i = who_am_i
        self.chip = mpu.chip_for(who_am_i) or mpu.MPU6050_CHIP
        self.accel_noise_std = accel_noise_std
        self.gyro_noise_std = gyro_noise_std
        self._rng = _generator(rng)
        self.acceleration: Vec3 = (0.0, 0.0, mpu.STANDARD_GRAVITY)
        self.rotation_rate: Vec3 = (0.0, 0.0, 0.0)
        self.temperature_c = 25.0
        self.registers = [0] * 256
        self._latched = [0] * mpu.SAMPLE_BYTES
        self._pointer = 0
        self.reset()

    @property
    def address(self) -> int:
        """The chip's I2C address."""
        return self._address

    def reset(self) -> None:
        """Power-on state: every register 0 but PWR_MGMT_1 (asleep) and WHO_AM_I."""
        self.registers = [0] * 256
        self.registers[mpu.PWR_MGMT_1] = mpu.SLEEP
        self.registers[mpu.WHO_AM_I] = self.who_am_i
        self._latched = [0] * mpu.SAMPLE_BYTES

    def set_motion(
        self,
        acceleration: Vec3 | None = None,
        rotation_rate: Vec3 | None = None,
        temperature_c: float | None = None,
    ) -> None:
        """Set what the chip senses (m/s^2 including gravity, rad/s, deg C)."""
        if acceleration is not None:
            self.acceleration = acceleration
        if rotation_rate is not None:
            self.rotation_rate = rotation_rate
        if temperature_c is not None:
            self.temperature_c = temperature_c

    @property
    def asleep(self) -> bool:
        """Whether the SLEEP bit is set (data registers then stay as they were)."""
        return bool(self.registers[mpu.PWR_MGMT_1] & mpu.SLEEP)

    def _latch(self) -> None:
        if self.asleep:
            return
        accel = mpu.AccelRange((self.registers[mpu.ACCEL_CONFIG] >> mpu.FS_SEL_SHIFT) & 3)
        gyro = mpu.GyroRange((self.registers[mpu.GYRO_CONFIG] >> mpu.FS_SEL_SHIFT) & 3)
        a = np.asarray(self.acceleration) + self.accel_noise_std * self._rng.standard_normal(3)
        w = np.asarray(self.rotation_rate) + self.gyro_noise_std * self._rng.standard_normal(3)
        sample = mpu.ImuSample(
            (float(a[0]), float(a[1]), float(a[2])),
            (float(w[0]), float(w[1]), float(w[2])),
            self.temperature_c,
        )
        self._latched = mpu.encode_sample(sample, accel, gyro, self.chip)

    def i2c_write(self, data: Sequence[int], now: float) -> None:
        """Set the register pointer, then write registers with auto-increment."""
        self._pointer = data[0]
        for value in data[1:]:
            register = self._pointer
            if register == mpu.PWR_MGMT_1 and value & mpu.DEVICE_RESET:
                self.reset()
            elif register != mpu.WHO_AM_I and not (
                mpu.ACCEL_XOUT_H <= register < mpu.ACCEL_XOUT_H + mpu.SAMPLE_BYTES
            ):
                self.registers[register] = value
            self._pointer = (self._pointer + 1) & 0xFF

    def i2c_read(self, length: int, now: float) -> list[int]:
        """Read registers from the pointer on; sensor data is latched for the whole burst."""
        self._latch()
        out = []
        for _ in range(length):
            offset = self._pointer - mpu.ACCEL_XOUT_H
            if 0 <= offset < mpu.SAMPLE_BYTES:
                out.append(self._latched[offset])
            else:
                out.append(self.registers[self._pointer])
            self._pointer = (self._pointer + 1) & 0xFF
        return out


# BH1750 measurement commands: (counts per lux, count step, typical time, one-time?).
# Low resolution is modelled as steps of 4 counts (about 3.3 lx; the datasheet says 4 lx).
_BH1750_MODES = {
    0x10: (BH1750_COUNTS_PER_LUX, 1, 0.120, False),
    0x11: (2 * BH1750_COUNTS_PER_LUX, 1, 0.120, False),
    0x13: (BH1750_COUNTS_PER_LUX, 4, 0.016, False),
    0x20: (BH1750_COUNTS_PER_LUX, 1, 0.120, True),
    0x21: (2 * BH1750_COUNTS_PER_LUX, 1, 0.120, True),
    0x23: (BH1750_COUNTS_PER_LUX, 4, 0.016, True),
}


class MockBH1750:
    """A BH1750 with a settable illuminance; results appear after the measurement time."""

    def __init__(
        self,
        address: int = BH1750_ADDRESS,
        lux: float = 0.0,
        lux_noise_std: float = 0.0,
        rng: np.random.Generator | int | None = 0,
    ) -> None:
        self._address = address
        self.lux = lux
        self.lux_noise_std = lux_noise_std
        self._rng = _generator(rng)
        self.powered = False
        self.mode: int | None = None
        self.data = 0
        self._started = 0.0

    @property
    def address(self) -> int:
        """The chip's I2C address."""
        return self._address

    def _measure(self, mode: int) -> int:
        counts_per_lux, step, _, _ = _BH1750_MODES[mode]
        lux = self.lux + self.lux_noise_std * float(self._rng.standard_normal())
        counts = step * round(lux * counts_per_lux / step)
        return min(max(counts, 0), 0xFFFF)

    def _update(self, now: float) -> None:
        if self.mode is None:
            return
        _, _, duration, one_time = _BH1750_MODES[self.mode]
        done = math.floor((now - self._started) / duration)
        if done < 1:
            return
        self.data = self._measure(self.mode)
        if one_time:
            self.mode = None
            self.powered = False
        else:
            self._started += done * duration

    def i2c_write(self, data: Sequence[int], now: float) -> None:
        """Commands: power down/on, reset (only when powered), measurement modes."""
        self._update(now)
        for command in data:
            if command == BH1750_POWER_DOWN:
                self.powered = False
                self.mode = None
            elif command == BH1750_POWER_ON:
                self.powered = True
            elif command == BH1750_RESET:
                if self.powered:
                    self.data = 0
            elif command in _BH1750_MODES and self.powered:
                self.mode = command
                self._started = now

    def i2c_read(self, length: int, now: float) -> list[int]:
        """The last finished measurement, high byte first."""
        self._update(now)
        out = [self.data >> 8, self.data & 0xFF]
        return (out + [0xFF] * length)[:length]


class MockPCF8591:
    """A PCF8591 with settable input voltages; each read byte is the previous conversion."""

    def __init__(
        self,
        address: int = PCF8591_ADDRESS,
        reference_v: float = 3.3,
        voltage_noise_std: float = 0.0,
        rng: np.random.Generator | int | None = 0,
    ) -> None:
        self._address = address
        self.reference_v = reference_v
        self.voltage_noise_std = voltage_noise_std
        self._rng = _generator(rng)
        self.voltages = [0.0, 0.0, 0.0, 0.0]
        self.control = 0
        self.dac = 0
        self._previous = 0x80  # what the first read after power-up returns

    @property
    def address(self) -> int:
        """The chip's I2C address."""
        return self._address

    def set_voltage(self, channel: int, volts: float) -> None:
        """The voltage on one analog input."""
        self.voltages[channel] = volts

    def code_of(self, volts: float) -> int:
        """The 8-bit code a voltage converts to."""
        return min(max(round(volts / self.reference_v * 255), 0), 255)

    def i2c_write(self, data: Sequence[int], now: float) -> None:
        """Control byte, then DAC value bytes."""
        self.control = data[0]
        for value in data[1:]:
            self.dac = value

    def i2c_read(self, length: int, now: float) -> list[int]:
        """Each byte sent is the previous conversion; a new one is made as it goes out."""
        out = []
        for _ in range(length):
            out.append(self._previous)
            channel = self.control & PCF8591_CHANNEL_MASK
            noise = self.voltage_noise_std * float(self._rng.standard_normal())
            self._previous = self.code_of(self.voltages[channel] + noise)
            if self.control & PCF8591_AUTO_INCREMENT:
                self.control = (self.control & ~PCF8591_CHANNEL_MASK) | ((channel + 1) & 3)
        return out


class MockPCA9685:
    """A PCA9685's register file, from which the pulse on each channel can be decoded."""

    def __init__(
        self, address: int = PCA9685_ADDRESS, oscillator_hz: float = pca.OSCILLATOR_HZ
    ) -> None:
        self._address = address
        self.oscillator_hz = oscillator_hz
        self.registers = [0] * 256
        self.restart_pending = False
        self._woke_at: float | None = None
        self._pointer = 0
        self.reset()

    @property
    def address(self) -> int:
        """The chip's I2C address."""
        return self._address

    def reset(self) -> None:
        """Power-on state: asleep, all channels full off, PRE_SCALE 0x1e (200 Hz)."""
        self.registers = [0] * 256
        self.registers[pca.MODE1] = pca.MODE1_SLEEP | pca.MODE1_ALLCALL
        self.registers[pca.MODE2] = pca.MODE2_OUTDRV
        for channel in range(pca.CHANNELS):
            self.registers[pca.channel_register(channel) + 3] = pca.LED_FULL
        self.registers[pca.PRE_SCALE] = 0x1E
        self.restart_pending = False
        self._woke_at = None

    @property
    def asleep(self) -> bool:
        """Whether MODE1.SLEEP is set (oscillator off, no pulses)."""
        return bool(self.registers[pca.MODE1] & pca.MODE1_SLEEP)

    @property
    def running(self) -> bool:
        """Whether the outputs send pulses (awake and not waiting for a RESTART)."""
        return not self.asleep and not self.restart_pending

    @property
    def period_s(self) -> float:
        """The PWM period the PRE_SCALE register gives."""
        return pca.period_s(self.registers[pca.PRE_SCALE], self.oscillator_hz)

    def counts(self, channel: int) -> tuple[int, int, bool, bool]:
        """A channel's (ON, OFF, full-on, full-off) from its registers."""
        base = pca.channel_register(channel)
        on_l, on_h, off_l, off_h = self.registers[base : base + 4]
        return (
            ((on_h & 0x0F) << 8) | on_l,
            ((off_h & 0x0F) << 8) | off_l,
            bool(on_h & pca.LED_FULL),
            bool(off_h & pca.LED_FULL),
        )

    def pulse_us(self, channel: int) -> float | None:
        """The high time per period (us) a channel sends; None when it sends no pulses."""
        on, off, full_on, full_off = self.counts(channel)
        if not self.running or full_off:
            return None
        if full_on:
            return self.period_s * 1e6
        return ((off - on) % pca.STEPS) * self.period_s / pca.STEPS * 1e6

    def _any_active(self) -> bool:
        return any(not self.counts(channel)[3] for channel in range(pca.CHANNELS))

    def _write_mode1(self, value: int, now: float) -> None:
        was_asleep = self.asleep
        sleep = bool(value & pca.MODE1_SLEEP)
        if sleep and not was_asleep:
            if self._any_active():
                self.restart_pending = True
            self._woke_at = None
        elif was_asleep and not sleep:
            self._woke_at = now
        if value & pca.MODE1_RESTART and not sleep and self.restart_pending:
            settled = self._woke_at is not None and now - self._woke_at >= pca.OSCILLATOR_SETTLE_S
            if settled:
                self.restart_pending = False
        restart = pca.MODE1_RESTART if self.restart_pending else 0
        self.registers[pca.MODE1] = (value & ~pca.MODE1_RESTART) | restart

    def _write_register(self, register: int, value: int, now: float) -> None:
        if register == pca.MODE1:
            self._write_mode1(value, now)
        elif register == pca.PRE_SCALE:
            if self.asleep:
                self.registers[register] = max(value, pca.PRESCALE_MIN)
        elif pca.ALL_LED_ON_L <= register < pca.ALL_LED_ON_L + 4:
            for channel in range(pca.CHANNELS):
                self.registers[pca.channel_register(channel) + register - pca.ALL_LED_ON_L] = value
        else:
            self.registers[register] = value

    def led_span(self, data: Sequence[int]) -> range | None:
        """The channels a write sets when it is an auto-increment write within LEDn registers."""
        offset = data[0] - pca.LED0_ON_L
        end = offset + len(data) - 1
        if offset < 0 or end > 4 * pca.CHANNELS or not self.registers[pca.MODE1] & pca.MODE1_AI:
            return None
        return range(offset // 4, (end + 3) // 4)

    def i2c_write(self, data: Sequence[int], now: float) -> None:
        """Set the pointer, then write; the pointer advances only with MODE1.AI set."""
        register = data[0]
        if self.led_span(data) is not None:
            # Plain registers, so one slice is the same as writing byte by byte.
            self.registers[register : register + len(data) - 1] = data[1:]
            self._pointer = (register + len(data) - 1) & 0xFF
            return
        self._pointer = register
        for value in data[1:]:
            self._write_register(self._pointer, value, now)
            if self.registers[pca.MODE1] & pca.MODE1_AI:
                self._pointer = (self._pointer + 1) & 0xFF

    def i2c_read(self, length: int, now: float) -> list[int]:
        """Read from the pointer (ALL_LED registers read as 0)."""
        out = []
        for _ in range(length):
            register = self._pointer
            all_led = pca.ALL_LED_ON_L <= register < pca.ALL_LED_ON_L + 4
            out.append(0 if all_led else self.registers[register])
            if self.registers[pca.MODE1] & pca.MODE1_AI:
                self._pointer = (self._pointer + 1) & 0xFF
        return out
