from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from firmware.hal.mock.chips import MockPCA9685
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.pi import MockPi
from firmware.hal.mock.smbus import MockSMBus
from firmware.hal.pca9685 import PCA9685
from firmware.hal.servo_calibration import ServoCalibration
from firmware.hal.servos import PCA9685Servos, PigpioServos, ServoBank, relax_on_signals

GPIOS = (17, 18, 27)
DT = 0.02


def pigpio_bank(**kwargs: float) -> tuple[MockPi, ServoBank, ManualClock]:
    clock = ManualClock()
    pi = MockPi(clock=clock)
    calibrations = [ServoCalibration(0), ServoCalibration(1, inverted=True), ServoCalibration(2)]
    options = {"max_speed_rad_s": 2.0, "ramp_time_s": 1.0, "enable_interval_s": 0.1} | kwargs
    bank = ServoBank(PigpioServos(pi, GPIOS), calibrations, sleep=clock.sleep, **options)
    return pi, bank, clock


def test_servos_are_switched_on_one_after_another() -> None:
    pi, bank, _ = pigpio_bank()
    bank.command([0.5, 0.5, 0.5], DT)
    assert [pi.pulse_us(g) > 0 for g in GPIOS] == [True, False, False]
    for _ in range(5):
        bank.command([0.5, 0.5, 0.5], DT)
    assert [pi.pulse_us(g) > 0 for g in GPIOS] == [True, True, False]
    for _ in range(5):
        bank.command([0.5, 0.5, 0.5], DT)
    assert all(pi.pulse_us(g) > 0 for g in GPIOS)


def test_slew_limit_and_ramp_bound_the_change_per_tick() -> None:
    _, bank, _ = pigpio_bank()
    rng = np.random.default_rng(3)
    previous = bank.positions
    elapsed = 0.0
    targets = np.zeros(3)
    for tick in range(300):
        if tick % 10 == 0:
            targets = rng.uniform(-0.8, 0.8, 3)
        bank.command(targets, DT)
        elapsed += DT
        since_enable = elapsed - 0.1 * np.arange(3)
        ramp_bound = 2.0 * np.clip(since_enable / 1.0, 0.0, 1.0) * DT
        change = np.abs(bank.positions - previous)
        assert np.all(change <= ramp_bound + 1e-12)
        assert np.all(change <= 2.0 * DT + 1e-12)
        previous = bank.positions
    assert elapsed > 1.3  # the ramp is over, the plain slew limit applies


def test_after_the_ramp_servos_reach_targets_at_full_speed() -> None:
    _, bank, _ = pigpio_bank(ramp_time_s=0.0, enable_interval_s=0.0)
    for _ in range(9):
        bank.command([0.7, -0.7, 0.0], DT)
    assert bank.positions == pytest.approx([0.36, -0.36, 0.0])
    for _ in range(20):
        bank.command([0.7, -0.7, 0.0], DT)
    assert bank.positions == pytest.approx([0.7, -0.7, 0.0])


def test_pulses_follow_calibration_and_stay_in_the_safe_range() -> None:
    pi, bank, _ = pigpio_bank(ramp_time_s=0.0, enable_interval_s=0.0)
    for _ in range(100):
        bank.command([10.0, 10.0, -10.0], DT)
    cal = bank.calibrations
    low, high = cal[0].safe_pulse_range_us
    assert all(low <= p.pulse_us <= high for p in pi.pulses)
    assert pi.pulse_us(17) == round(high)
    assert pi.pulse_us(18) == round(low)  # inverted servo
    assert pi.pulse_us(27) == round(low)


def test_relax_turns_pulses_off_and_the_next_command_ramps_again() -> None:
    pi, bank, _ = pigpio_bank()
    for _ in range(100):
        bank.command([0.5, 0.5, 0.5], DT)
    bank.relax()
    assert bank.relaxed
    assert [pi.pulse_us(g) for g in GPIOS] == [0, 0, 0]
    assert [pi.pulses_on(g)[-1].pulse_us for g in GPIOS] == [0, 0, 0]
    before = bank.positions
    bank.command([-0.5, -0.5, -0.5], DT)
    assert np.abs(bank.positions - before).max() <= 2.0 * (DT / 1.0) * DT + 1e-12


def test_park_reaches_the_pose_and_holds_it() -> None:
    pi, bank, clock = pigpio_bank()
    ticks = bank.park([0.3, -0.2, 0.1])
    assert bank.positions == pytest.approx([0.3, -0.2, 0.1])
    assert clock.now == pytest.approx(ticks * DT)
    assert not bank.relaxed
    assert pi.pulse_us(17) == round(bank.calibrations[0].pulse_us(0.3))


def test_bad_targets_are_rejected_before_anything_moves() -> None:
    pi, bank, _ = pigpio_bank()
    with pytest.raises(ValueError, match="3 values"):
        bank.command([0.1, 0.2], DT)
    with pytest.raises(ValueError, match="non-finite"):
        bank.command([0.1, float("nan"), 0.0], DT)
    assert pi.pulses == []


def test_bank_rejects_channels_the_backend_lacks() -> None:
    with pytest.raises(ValueError, match="channel 3 does not exist"):
        ServoBank(PigpioServos(MockPi(), GPIOS), [ServoCalibration(3)])


def test_sigterm_relaxes_the_servos_then_exits() -> None:
    pi, bank, _ = pigpio_bank()
    for _ in range(30):
        bank.command([0.2, 0.2, 0.2], DT)
    # Another test's library (Ray, a process pool) may have left a handler: start from the default.
    outer = signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        restore = relax_on_signals(bank, (signal.SIGTERM,))
        try:
            with pytest.raises(SystemExit) as exited:
                os.kill(os.getpid(), signal.SIGTERM)
            assert exited.value.code == 128 + signal.SIGTERM
        finally:
            restore()
        assert [pi.pulse_us(g) for g in GPIOS] == [0, 0, 0]
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    finally:
        signal.signal(signal.SIGTERM, outer)


def pca_bank() -> tuple[MockSMBus, MockPCA9685, ServoBank, PCA9685Servos]:
    clock = ManualClock()
    chip = MockPCA9685()
    bus = MockSMBus([chip], clock=clock)
    pca = PCA9685(bus, sleep=clock.sleep)
    pca.setup()
    backend = PCA9685Servos(pca, sleep=clock.sleep)
    calibrations = [ServoCalibration(0), ServoCalibration(4)]
    bank = ServoBank(backend, calibrations, ramp_time_s=0.0, enable_interval_s=0.0)
    return bus, chip, bank, backend


def test_pca9685_backend_drives_the_chip_and_skips_unchanged_channels() -> None:
    bus, chip, bank, _ = pca_bank()
    bank.command([0.0, 0.0], DT)
    assert chip.pulse_us(0) == pytest.approx(1500.0, abs=2.5)
    assert chip.pulse_us(4) == pytest.approx(1500.0, abs=2.5)
    writes = len(bus.log)
    bank.command([0.0, 0.0], DT)
    assert len(bus.log) == writes
    bank.relax()
    assert chip.pulse_us(0) is None and chip.pulse_us(4) is None


def test_pca9685_backend_survives_nacks_and_a_stuck_bus() -> None:
    bus, chip, bank, backend = pca_bank()
    bus.nack_next(2)
    bank.command([0.1, 0.1], DT)
    assert backend.write_failures == 0
    assert chip.pulse_us(0) == pytest.approx(bank.calibrations[0].pulse_us(0.1), abs=2.5)
    bus.stick()
    bank.command([0.2, 0.2], DT)  # does not raise
    assert backend.write_failures == 2
    bus.unstick()
    bank.command([0.2, 0.2], DT)
    assert chip.pulse_us(4) == pytest.approx(bank.calibrations[1].pulse_us(0.2), abs=2.5)
