"""Light sensors behind one interface: a BH1750 lux meter, or a photocell on a PCF8591 ADC.

Fertility is decided on the normalised level (thesis: 85 % of the light source's maximum),
so both sensors give a level in 0..1 together with their raw value and a stale flag.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from functools import partial
from typing import Protocol

from firmware.hal.buses import DeviceError, SMBusLike
from firmware.hal.i2c_retry import DEFAULT_RETRY, Reading, RetryPolicy, StaleGuard, with_retries
from firmware.hal.pins import BH1750_ADDRESS, PCF8591_ADDRESS, PCF8591_PHOTOCELL_CHANNEL


@dataclass(frozen=True)
class LightReading:
    """A light measurement: level 0..1, the sensor's raw value, and whether it is stale."""

    level: float
    raw: float  # lux (BH1750) or ADC code 0..255 (PCF8591)
    stale: bool = False


class LightSensor(Protocol):
    """What the life-state machine reads to decide fertility."""

    def setup(self) -> None:
        """Configure the chip; raises DeviceError when it is absent."""
        ...

    def read(self) -> LightReading:
        """The current light level; never raises (stale on bus faults)."""
        ...


def _clip01(value: float) -> float:
    return min(max(value, 0.0), 1.0)


# BH1750 commands (it has no registers).
BH1750_POWER_DOWN = 0x00
BH1750_POWER_ON = 0x01
BH1750_RESET = 0x07  # clears the data register; only accepted while powered on
BH1750_COUNTS_PER_LUX = 1.2  # at the default measurement time (MTreg 69)
DEFAULT_FULL_SCALE_LUX = 1000.0  # lux that counts as level 1: measure at your light source


class BH1750Mode(Enum):
    """Continuous measurement modes, valued by their command byte."""

    HIGH_RES = 0x10  # 1 lx resolution, 120 ms typical
    LOW_RES = 0x13  # 4 lx resolution, 16 ms typical

    @property
    def measurement_s(self) -> float:
        """The datasheet's maximum measurement time."""
        return 0.180 if self is BH1750Mode.HIGH_RES else 0.024


def lux_from_bytes(high: int, low: int) -> float:
    """Illuminance (lx) of the two bytes a BH1750 sends: ((b0 << 8) | b1) / 1.2."""
    return ((high << 8) | low) / BH1750_COUNTS_PER_LUX


class BH1750:
    """ROHM BH1750 ambient light sensor in continuous mode.

    SMBus has no plain two-byte read, so a read sends the mode command and then reads two
    bytes; the command restarts the measurement and the bytes are the last finished one.
    Reads are therefore spaced by the measurement time; in between, the last value is kept.
    """

    def __init__(
        self,
        bus: SMBusLike,
        address: int = BH1750_ADDRESS,
        mode: BH1750Mode = BH1750Mode.HIGH_RES,
        full_scale_lux: float = DEFAULT_FULL_SCALE_LUX,
        policy: RetryPolicy = DEFAULT_RETRY,
        sleep: Callable[[float], None] = time.sleep,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not full_scale_lux > 0.0:
            raise ValueError(f"BH1750 at 0x{address:02x}: full_scale_lux must be > 0")
        self.bus = bus
        self.address = address
        self.mode = mode
        self.full_scale_lux = full_scale_lux
        self._policy = policy
        self._sleep = sleep
        self._clock = clock
        self._guard = StaleGuard(0.0, policy, sleep)
        self._last: LightReading = LightReading(0.0, 0.0, stale=True)
        self._read_at: float | None = None

    def setup(self) -> None:
        """Power on, reset, start continuous measurement and wait for the first result."""
        try:
            for command in (BH1750_POWER_ON, BH1750_RESET, self.mode.value):
                write = partial(self.bus.write_byte, self.address, command)
                with_retries(write, self._policy, self._sleep)
        except OSError as error:
            raise DeviceError(
                f"BH1750 at 0x{self.address:02x} does not answer ({error}): "
                "check wiring and the ADDR pin (0x23 low, 0x5c high)"
            ) from error
        self._sleep(self.mode.measurement_s)
        self._read_at = None

    def _lux(self) -> float:
        high, low = self.bus.read_i2c_block_data(self.address, self.mode.value, 2)
        return lux_from_bytes(high, low)

    def read(self) -> LightReading:
        """The illuminance as a level of full_scale_lux (and in lux as raw)."""
        now = self._clock()
        if self._read_at is not None and now - self._read_at < self.mode.measurement_s:
            return self._last
        self._read_at = now
        reading: Reading[float] = self._guard.read(self._lux)
        lux = reading.value
        self._last = LightReading(_clip01(lux / self.full_scale_lux), lux, reading.stale)
        return self._last


# PCF8591 control byte.
PCF8591_ANALOG_OUTPUT_ENABLE = 0x40
PCF8591_AUTO_INCREMENT = 0x04
PCF8591_CHANNEL_MASK = 0x03  # with input programming 00: four single-ended inputs
PCF8591_FULL_SCALE = 255


class PCF8591:
    """NXP PCF8591 8-bit ADC; each read returns the conversion made during the previous one."""

    def __init__(self, bus: SMBusLike, address: int = PCF8591_ADDRESS) -> None:
        if not 0x48 <= address <= 0x4F:
            raise ValueError(f"PCF8591: address 0x{address:02x} is not 0x48..0x4f")
        self.bus = bus
        self.address = address

    def read_code(self, channel: int) -> int:
        """A fresh conversion (0..255) of one input: select it, drop the stale byte, read."""
        if not 0 <= channel <= 3:
            raise ValueError(f"PCF8591 at 0x{self.address:02x}: channel {channel} is not 0..3")
        self.bus.write_byte(self.address, channel & PCF8591_CHANNEL_MASK)
        self.bus.read_byte(self.address)  # the previous conversion (or 0x80 after power-up)
        return self.bus.read_byte(self.address)


class PCF8591Photocell:
    """A photocell divider on a PCF8591 input (the 2016 robot: light = 1 - adc/255)."""

    def __init__(
        self,
        bus: SMBusLike,
        address: int = PCF8591_ADDRESS,
        channel: int = PCF8591_PHOTOCELL_CHANNEL,
        inverted: bool = True,  # more light, lower voltage (photocell on the ground side)
        policy: RetryPolicy = DEFAULT_RETRY,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        if not 0 <= channel <= 3:
            raise ValueError(f"PCF8591 at 0x{address:02x}: channel {channel} is not 0..3")
        self.adc = PCF8591(bus, address)
        self.channel = channel
        self.inverted = inverted
        self._policy = policy
        self._sleep = sleep
        self._guard = StaleGuard(0, policy, sleep)
        # The last guard reading, the inversion it was read with, and its light reading.
        self._last: tuple[Reading[int], bool, LightReading] | None = None

    def setup(self) -> None:
        """Select the input and make one conversion; raises DeviceError when absent."""
        try:
            with_retries(lambda: self.adc.read_code(self.channel), self._policy, self._sleep)
        except OSError as error:
            raise DeviceError(
                f"PCF8591 at 0x{self.adc.address:02x} does not answer ({error}): "
                "check wiring and the A0..A2 pins (0x48..0x4f)"
            ) from error

    def _code(self) -> int:
        return self.adc.read_code(self.channel)

    def level_of(self, code: int) -> float:
        """The light level of an ADC code."""
        fraction = code / PCF8591_FULL_SCALE
        return _clip01(1.0 - fraction if self.inverted else fraction)

    def read(self) -> LightReading:
        """The light level; the ADC code as raw (the same object while the reading holds)."""
        reading = self._guard.read(self._code)
        last = self._last
        if last is None or last[0] is not reading or last[1] != self.inverted:
            light = LightReading(self.level_of(reading.value), float(reading.value), reading.stale)
            last = self._last = (reading, self.inverted, light)
        return last[2]
