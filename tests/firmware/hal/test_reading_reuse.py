"""Unchanged sensor values and LED states are handed out or skipped, not redone per tick."""

from __future__ import annotations

import pytest

from firmware.hal.i2c_retry import EREMOTEIO, RetryPolicy, StaleGuard
from firmware.hal.light import PCF8591Photocell
from firmware.hal.mock.chips import MockPCF8591
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.pi import MockPi, MockPigpioError
from firmware.hal.mock.smbus import MockSMBus
from firmware.hal.status_led import LifeLed, StatusLed


def test_the_guard_repeats_a_fresh_reading_of_the_same_value_and_not_a_stale_one() -> None:
    guard: StaleGuard[int] = StaleGuard(-1, RetryPolicy(attempts=1), lambda s: None)
    values = iter([7, 7, 8, None, None, 8, 8])

    def read() -> int:
        value = next(values)
        if value is None:
            raise OSError(EREMOTEIO, "nack")
        return value

    first = guard.read(read)
    assert guard.read(read) is first and first.value == 7 and not first.stale
    changed = guard.read(read)
    assert changed is not first and changed.value == 8
    stale = [guard.read(read), guard.read(read)]
    assert [(r.value, r.stale, r.failures) for r in stale] == [(8, True, 1), (8, True, 2)]
    back = guard.read(read)
    assert back is not changed and (back.value, back.stale, back.failures) == (8, False, 0)
    assert guard.read(read) is back and guard.failures == 0


def test_the_photocell_repeats_its_light_reading_while_the_code_holds() -> None:
    clock = ManualClock()
    adc = MockPCF8591(rng=0)
    adc.set_voltage(0, 1.0)
    bus = MockSMBus([adc], clock=clock)
    photocell = PCF8591Photocell(bus, channel=0, sleep=clock.sleep)
    photocell.setup()
    first = photocell.read()
    assert photocell.read() is first
    assert first.raw == adc.code_of(1.0) and first.level == 1.0 - first.raw / 255
    adc.set_voltage(0, 2.0)
    darker = photocell.read()
    assert darker is not first and darker.raw == adc.code_of(2.0)
    photocell.inverted = False
    assert photocell.read().level == darker.raw / 255
    bus.stick()
    stale = photocell.read()
    assert stale.stale and stale.raw == darker.raw
    bus.unstick()
    assert not photocell.read().stale


def test_the_led_skips_a_repeated_state_and_retries_after_a_failed_write() -> None:
    pi = MockPi()
    led = StatusLed(pi)
    led.setup()
    led.show(LifeLed.FERTILE)
    writes = len(pi.writes)
    for _ in range(3):
        led.show(LifeLed.FERTILE)
    assert len(pi.writes) == writes
    pi.connected = False  # the daemon went away: the write fails, nothing is taken as lit
    with pytest.raises(MockPigpioError):
        led.show(LifeLed.MATING)
    pi.connected = True
    led.show(LifeLed.MATING)
    assert led.shown == LifeLed.MATING.rgb and len(pi.writes) == writes + 3
    led.show("red")  # the same colour by name: nothing to write
    assert len(pi.writes) == writes + 3
