"""The per-tick fast paths give exactly what the channel-by-channel, scalar paths gave."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest

from firmware.hal import mpu6050 as mpu
from firmware.hal import pca9685 as pca
from firmware.hal.i2c_retry import EREMOTEIO, RetryPolicy, StaleGuard
from firmware.hal.mock.chips import MockMPU6050, MockPCA9685
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.smbus import MockSMBus
from firmware.hal.servo_calibration import CalibrationTable, ServoCalibration
from firmware.hal.servos import PCA9685Servos, ServoBank
from genome.parts import MG90S

DT = 0.02


def random_calibrations(rng: np.random.Generator, channels: range) -> list[ServoCalibration]:
    calibrations = []
    for channel in channels:
        zero = rng.uniform(1300.0, 1700.0)
        calibrations.append(
            ServoCalibration(
                channel,
                pulse_at_minus_us=zero - rng.uniform(400.0, 750.0),
                pulse_at_zero_us=zero,
                pulse_at_plus_us=zero + rng.uniform(400.0, 750.0),
                inverted=bool(rng.integers(2)),
                trim_rad=rng.uniform(-0.2, 0.2),
            )
        )
    return calibrations


def pca_rig(
    channels: range = range(16), clock: ManualClock | None = None
) -> tuple[MockSMBus, MockPCA9685, PCA9685Servos]:
    clock = clock or ManualClock()
    chip = MockPCA9685()
    bus = MockSMBus([chip], clock=clock)
    driver = pca.PCA9685(bus, sleep=clock.sleep)
    driver.setup()
    bus.log.clear()
    return bus, chip, PCA9685Servos(driver, sleep=clock.sleep)


def test_calibration_table_is_bit_for_bit_the_scalar_map() -> None:
    rng = np.random.default_rng(7)
    calibrations = random_calibrations(rng, range(16))
    table = CalibrationTable(calibrations)
    for _ in range(300):
        angles = rng.uniform(-2.0, 2.0, 16)  # well past the ends too
        pulses = table.pulses_us(angles)
        expected = [c.pulse_us(float(a)) for c, a in zip(calibrations, angles, strict=True)]
        assert pulses.tolist() == expected
        for cal, pulse in zip(calibrations, pulses, strict=True):
            low, high = cal.safe_pulse_range_us
            assert low <= pulse <= high
    lows = [c.angle_limits_rad[0] for c in calibrations]
    assert table.angle_low.tolist() == lows
    with pytest.raises(ValueError, match="finite"):
        table.pulses_us(np.full(16, np.nan))


def test_block_writes_land_as_the_same_registers_as_channel_writes() -> None:
    rng = np.random.default_rng(3)
    _, chip_a, one_by_one = pca_rig()
    bus_b, chip_b, blocks = pca_rig()
    for tick in range(50):
        pulses = rng.integers(500, 2501, 16).tolist()
        if tick == 0:
            blocks.set_pulses_us(list(range(16)), pulses)
            assert [(t.register, len(t.data)) for t in bus_b.log] == [
                (pca.LED0_ON_L, 32),
                (pca.LED0_ON_L + 32, 32),
            ]
        for channel, pulse in enumerate(pulses):
            one_by_one.set_pulse_us(channel, pulse)
        blocks.set_pulses_us(list(range(16)), pulses)
        assert chip_b.registers == chip_a.registers
        for channel, pulse in enumerate(pulses):
            assert chip_b.pulse_us(channel) == pytest.approx(pulse, abs=2.5)
    assert all(len(t.data) <= pca.BLOCK_MAX_BYTES for t in bus_b.log)


def test_only_changed_channels_are_written_in_consecutive_runs() -> None:
    bus, chip, servos = pca_rig()
    channels = [9, 0, 1, 2, 3, 8, 5]  # any order
    servos.set_pulses_us(channels, [1500] * 7)
    runs = [(t.register, len(t.data) // 4) for t in bus.log]
    assert runs == [(pca.channel_register(0), 4), (pca.channel_register(5), 1),
                    (pca.channel_register(8), 2)]  # fmt: skip
    bus.log.clear()
    servos.set_pulses_us(channels, [1500, 1500, 1700, 1500, 1500, 1500, 1500])
    assert [(t.register, len(t.data)) for t in bus.log] == [(pca.channel_register(1), 4)]
    assert chip.pulse_us(1) == pytest.approx(1700.0, abs=2.5)
    bus.log.clear()
    servos.set_pulses_us(channels, [1500, 1500, 1700, 1500, 1500, 1500, 1500])
    assert bus.log == []


def test_a_failed_block_is_counted_once_and_rewritten_next_time() -> None:
    bus, chip, servos = pca_rig()
    servos.set_pulses_us(list(range(8)), [1500] * 8)
    bus.stick()
    servos.set_pulses_us(list(range(8)), [1600] * 8)
    assert servos.write_failures == 1
    bus.unstick()
    bus.log.clear()
    servos.set_pulses_us(list(range(8)), [1600] * 8)
    assert len(bus.log) == 1 and len(bus.log[0].data) == 32
    assert all(chip.pulse_us(c) == pytest.approx(1600.0, abs=2.5) for c in range(8))


def test_set_channels_checks_its_span() -> None:
    _, chip, servos = pca_rig()
    driver = servos.pca
    driver.set_channels(14, [100, None])
    assert chip.pulse_us(15) is None and chip.counts(14)[:2] == (pca.stagger_on(14), 100 + 3584)
    with pytest.raises(ValueError, match=r"1\.\.8"):
        driver.set_channels(0, [100] * 9)
    with pytest.raises(ValueError, match=r"within 0\.\.15"):
        driver.set_channels(15, [100, 100])
    with pytest.raises(ValueError, match=r"0\.\.15"):
        servos.set_pulses_us([16], [1500])


def reference_bank_pulses(
    calibrations: list[ServoCalibration], targets: list[np.ndarray], ramp_s: float, every_s: float
) -> list[list[tuple[int, int]]]:
    """The bank's rules, servo by servo in plain Python (the former per-channel loop)."""
    positions = [0.0] * len(calibrations)
    since = 0.0
    out = []
    for wanted in targets:
        since += DT
        sent = []
        for i, cal in enumerate(calibrations):
            low, high = cal.angle_limits_rad
            target = min(max(float(wanted[i]), low), high)
            fraction = min(max((since - every_s * i) / ramp_s, 0.0), 1.0)
            limit = MG90S.speed_rad_s * fraction
            step = min(max(target - positions[i], -limit * DT), limit * DT)
            positions[i] += step
            if limit > 0.0:
                sent.append((cal.channel, round(cal.pulse_us(positions[i]))))
        out.append(sent)
    return out


class Recorder:
    """A backend that keeps what each tick sent."""

    channel_count = 16

    def __init__(self) -> None:
        self.ticks: list[list[tuple[int, int]]] = []

    def set_pulse_us(self, channel: int, pulse_us: int) -> None:
        self.ticks.append([(channel, pulse_us)])

    def set_off(self, channel: int) -> None:
        self.ticks.append([(channel, 0)])

    def set_pulses_us(self, channels: Sequence[int], pulses_us: Sequence[int]) -> None:
        self.ticks.append(list(zip(channels, pulses_us, strict=True)))


def test_vectorised_bank_sends_what_the_per_servo_rules_give() -> None:
    rng = np.random.default_rng(11)
    calibrations = random_calibrations(rng, range(16))
    targets = [rng.uniform(-1.5, 1.5, 16) for _ in range(250)]  # past the limits too
    recorder = Recorder()
    bank = ServoBank(recorder, calibrations, ramp_time_s=1.0, enable_interval_s=0.05)
    for wanted in targets:
        bank.command(wanted, DT)
    assert recorder.ticks == reference_bank_pulses(calibrations, targets, 1.0, 0.05)
    bank.relax()
    recorder.ticks.clear()
    bank.command(np.zeros(16), DT)  # ramps again: only the first servo is enabled
    assert [c for c, _ in recorder.ticks[0]] == [calibrations[0].channel]


def test_bank_on_a_pca9685_keeps_every_pulse_in_the_safe_range() -> None:
    rng = np.random.default_rng(5)
    calibrations = random_calibrations(rng, range(16))
    _, chip, servos = pca_rig()
    bank = ServoBank(servos, calibrations, ramp_time_s=0.0, enable_interval_s=0.0)
    for _ in range(200):
        bank.command(rng.choice([-10.0, 10.0], 16), DT)
        # The pulse is rounded to 1 us, then to the chip's 4.88 us steps.
        slack = 0.5 + chip.period_s / pca.STEPS / 2 * 1e6
        for cal in calibrations:
            low, high = cal.safe_pulse_range_us
            pulse = chip.pulse_us(cal.channel)
            assert pulse is not None and low - slack <= pulse <= high + slack


def test_guard_retries_after_a_first_failure_exactly_like_the_policy() -> None:
    waits: list[float] = []
    guard: StaleGuard[int] = StaleGuard(-1, RetryPolicy(attempts=3, backoff_s=0.001), waits.append)
    calls = 0

    def flaky() -> int:
        nonlocal calls
        calls += 1
        if calls <= 2:
            raise OSError(EREMOTEIO, "nack")
        return 42

    assert guard.read(flaky).value == 42
    assert (calls, waits) == (3, [0.001, 0.002])

    def forbidden() -> int:
        raise OSError(13, "permission")  # not a bus error: no retry

    reading = guard.read(forbidden)
    assert (reading.value, reading.stale, reading.failures, len(waits)) == (42, True, 1, 2)


def test_imu_read_is_the_raw_sample_minus_the_bias() -> None:
    clock = ManualClock()
    chip = MockMPU6050()
    chip.set_motion((0.3, -1.2, 9.7), (0.05, -0.4, 1.1), 31.0)
    imu = mpu.MPU6050(MockSMBus([chip], clock=clock), sleep=clock.sleep)
    imu.setup()
    imu.gyro_bias_rad_s = (0.01, -0.02, 0.03)
    raw = imu.read_raw()
    sample = imu.read().value
    assert sample.acceleration == raw.acceleration
    assert sample.temperature_c == raw.temperature_c
    expected = tuple(w - b for w, b in zip(raw.rotation_rate, imu.gyro_bias_rad_s, strict=True))
    assert sample.rotation_rate == expected
    assert sample.acceleration == pytest.approx((0.3, -1.2, 9.7), abs=0.005)
    assert math.isclose(sample.rotation_rate[2], 1.1 - 0.03, abs_tol=0.001)
