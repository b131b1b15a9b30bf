"""A fake `pigpio.pi` that records every servo pulse and GPIO write, with pigpio's checks.

With `log=False` nothing is recorded (the twin: a long run would grow the records without
bound); the pulses and levels a GPIO sends now are kept either way.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from firmware.hal.buses import PIGPIO_OUTPUT
from firmware.hal.pins import RgbPins
from firmware.hal.status_led import COLOURS

SERVO_PULSE_RANGE_US = (500, 2500)
GPIO_COUNT = 54
USER_GPIO_COUNT = 32
MODES = range(8)  # INPUT, OUTPUT, ALT5, ALT4, ALT0..ALT3


class MockPigpioError(Exception):
    """What pigpio.error would say for the same bad call."""


@dataclass(frozen=True)
class PulseRecord:
    """One set_servo_pulsewidth call: GPIO, pulse width (us, 0 = off) and clock time."""

    gpio: int
    pulse_us: int
    time: float


@dataclass(frozen=True)
class WriteRecord:
    """One GPIO level write and its clock time."""

    gpio: int
    level: int
    time: float


class MockPi:
    """Stands in for `pigpio.pi()`; the clock is injectable so the twin can pass sim time."""

    def __init__(
        self,
        clock: Callable[[], float] = time.monotonic,
        connected: bool = True,
        log: bool = True,
    ) -> None:
        self.connected = connected
        self._clock = clock
        self._logging = log
        self.pulses: list[PulseRecord] = []
        self.writes: list[WriteRecord] = []
        self.modes: dict[int, int] = {}
        self.levels: dict[int, int] = {}
        self._servo: dict[int, int] = {}

    def _check_connected(self) -> None:
        if not self.connected:
            raise MockPigpioError("not connected to the pigpio daemon")

    def set_mode(self, gpio: int, mode: int) -> int:
        """Set a GPIO's mode (0..53, mode 0..7)."""
        self._check_connected()
        if not 0 <= gpio < GPIO_COUNT:
            raise MockPigpioError(f"GPIO {gpio} not 0-53")
        if mode not in MODES:
            raise MockPigpioError(f"mode {mode} not 0-7")
        self.modes[gpio] = mode
        return 0

    def write(self, gpio: int, level: int) -> int:
        """Drive a GPIO (it becomes an output, and its servo pulses stop, like pigpio)."""
        self._check_connected()
        if not 0 <= gpio < GPIO_COUNT:
            raise MockPigpioError(f"GPIO {gpio} not 0-53")
        if level not in (0, 1):
            raise MockPigpioError(f"level {level} not 0-1")
        self.modes[gpio] = PIGPIO_OUTPUT
        self._servo.pop(gpio, None)
        self.levels[gpio] = level
        if self._logging:
            self.writes.append(WriteRecord(gpio, level, self._clock()))
        return 0

    def set_servo_pulsewidth(self, user_gpio: int, pulsewidth: int) -> int:
        """Start (500..2500 us) or stop (0) servo pulses on a user GPIO, recording the call."""
        self._check_connected()
        if not 0 <= user_gpio < USER_GPIO_COUNT:
            raise MockPigpioError(f"GPIO {user_gpio} not 0-31")
        width = int(pulsewidth)
        low, high = SERVO_PULSE_RANGE_US
        if width != 0 and not low <= width <= high:
            raise MockPigpioError(f"pulsewidth {width} not 0 or {low}-{high}")
        self.modes[user_gpio] = PIGPIO_OUTPUT
        if width == 0:
            self._servo.pop(user_gpio, None)
        else:
            self._servo[user_gpio] = width
        if self._logging:
            self.pulses.append(PulseRecord(user_gpio, width, self._clock()))
        return 0

    def get_servo_pulsewidth(self, user_gpio: int) -> int:
        """The pulse width being sent; like pigpio, an error if the GPIO sends none."""
        self._check_connected()
        if user_gpio not in self._servo:
            raise MockPigpioError(f"GPIO {user_gpio} is not in use for servo pulses")
        return self._servo[user_gpio]

    def stop(self) -> None:
        """Disconnect (further calls fail, like a closed pigpio connection)."""
        self.connected = False

    def pulse_us(self, gpio: int) -> int:
        """The pulse width a GPIO sends now (0 when none): what the servo sees."""
        return self._servo.get(gpio, 0)

    def led_colour(self, pins: RgbPins) -> str:
        """The colour name a status LED on these pins shows now ("off" for none)."""
        lit = tuple(
            bool(self.levels.get(g, int(pins.active_low))) != pins.active_low for g in pins.gpios
        )
        return next((name for name, rgb in COLOURS.items() if rgb == lit), "off")

    def pulses_on(self, gpio: int) -> list[PulseRecord]:
        """Every recorded pulse command on one GPIO, in order."""
        return [p for p in self.pulses if p.gpio == gpio]
