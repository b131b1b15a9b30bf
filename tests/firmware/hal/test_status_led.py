from __future__ import annotations

import pytest

from firmware.hal.buses import PIGPIO_OUTPUT
from firmware.hal.mock.pi import MockPi
from firmware.hal.pins import RgbPins
from firmware.hal.status_led import LifeLed, StatusLed

R, G, B = 15, 14, 4


def levels(pi: MockPi) -> tuple[int, int, int]:
    return (pi.levels[R], pi.levels[G], pi.levels[B])


def test_setup_makes_outputs_and_switches_off_active_low() -> None:
    pi = MockPi()
    led = StatusLed(pi)
    led.setup()
    assert all(pi.modes[g] == PIGPIO_OUTPUT for g in (R, G, B))
    assert levels(pi) == (1, 1, 1)


@pytest.mark.parametrize(
    ("state", "lit"),
    [
        (LifeLed.LEARNING, (0, 1, 0)),
        (LifeLed.EVALUATING, (0, 1, 1)),
        (LifeLed.FERTILE, (1, 1, 0)),
        (LifeLed.MATING, (1, 0, 0)),
        (LifeLed.COOLDOWN, (0, 0, 1)),
    ],
)
def test_thesis_colours_per_life_state(state: LifeLed, lit: tuple[int, int, int]) -> None:
    pi = MockPi()
    led = StatusLed(pi)
    led.setup()
    led.show(state)
    assert levels(pi) == tuple(1 - v for v in lit)  # active low


def test_active_high_and_colour_names() -> None:
    pi = MockPi()
    led = StatusLed(pi, RgbPins(5, 6, 13, active_low=False))
    led.setup()
    led.show("magenta")
    assert (pi.levels[5], pi.levels[6], pi.levels[13]) == (1, 0, 1)
    with pytest.raises(ValueError, match="unknown colour 'pink'"):
        led.show("pink")


def test_unchanged_colour_is_not_rewritten() -> None:
    pi = MockPi()
    led = StatusLed(pi)
    led.setup()
    led.show(LifeLed.FERTILE)
    writes = len(pi.writes)
    led.show("yellow")
    assert len(pi.writes) == writes
