"""The RGB status LED that shows a robot's life state (thesis colours) on three GPIOs."""

from __future__ import annotations

from enum import Enum
from types import MappingProxyType

from firmware.hal.buses import PIGPIO_OUTPUT, PigpioLike
from firmware.hal.pins import RgbPins

Rgb = tuple[bool, bool, bool]

COLOURS = MappingProxyType(
    {
        "off": (False, False, False),
        "red": (True, False, False),
        "green": (False, True, False),
        "blue": (False, False, True),
        "yellow": (True, True, False),
        "cyan": (False, True, True),
        "magenta": (True, False, True),
        "white": (True, True, True),
    }
)


class LifeLed(Enum):
    """Life states the LED shows, valued by their colour's name."""

    LEARNING = "green"  # also "normal": the thesis robot's default colour
    EVALUATING = "cyan"
    FERTILE = "yellow"
    MATING = "red"
    COOLDOWN = "blue"  # our choice: the thesis gives none; blue is unused and unmistakable
    OFF = "off"

    @property
    def rgb(self) -> Rgb:
        """Which of red, green, blue are lit."""
        return COLOURS[self.value]


class StatusLed:
    """An RGB LED on three GPIOs (active low on the 2016 robot)."""

    def __init__(self, pi: PigpioLike, pins: RgbPins | None = None) -> None:
        self.pi = pi
        self.pins = RgbPins() if pins is None else pins
        self._shown: Rgb | None = None
        self._shown_state: LifeLed | str | None = None  # what `_shown` was last asked as

    def setup(self) -> None:
        """Make the three pins outputs and switch the LED off."""
        for gpio in self.pins.gpios:
            self.pi.set_mode(gpio, PIGPIO_OUTPUT)
        self._shown = self._shown_state = None
        self.show(LifeLed.OFF)

    @property
    def shown(self) -> Rgb | None:
        """The colour last written (None before setup)."""
        return self._shown

    def show(self, state: LifeLed | str) -> None:
        """Light the colour of a life state, or a colour by name ('cyan', 'off', ...)."""
        if state is self._shown_state:
            return  # asked again for what is lit (the runtime asks every tick)
        if isinstance(state, LifeLed):
            rgb = state.rgb
        elif state in COLOURS:
            rgb = COLOURS[state]
        else:
            raise ValueError(f"status LED: unknown colour {state!r}; known: {', '.join(COLOURS)}")
        if rgb != self._shown:
            for gpio, lit in zip(self.pins.gpios, rgb, strict=True):
                self.pi.write(gpio, int(lit != self.pins.active_low))
            self._shown = rgb
        self._shown_state = state
