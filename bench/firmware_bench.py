"""Firmware figures: 50 Hz tick jitter with the other core busy, CPU time per tick (16 hinges).

Run: .venv/bin/python bench/firmware_bench.py [--seconds 20]
Targets (issue 4): jitter p99 <= 2 ms; CPU time per tick <= 1 ms for a 16-hinge robot on
mocked I2C (PCA9685 + MPU-6050 + BH1750 on a MockSMBus).
"""

from __future__ import annotations

import argparse
import multiprocessing
import time

import numpy as np

from firmware.brains.base import SensorReadings
from firmware.config import HardwareConfig, RobotConfig, ServoConfig
from firmware.hal.servo_calibration import ServoCalibration
from firmware.runtime.core import RobotCore
from firmware.runtime.hardware import open_hardware
from firmware.runtime.learners import make_learner
from firmware.runtime.runner import RealTimeRunner


def _busy(stop_at: float) -> None:
    while time.monotonic() < stop_at:
        pass


def robot16() -> RobotConfig:
    """A 16-hinge robot on a PCA9685 with an MPU-6050 and a BH1750."""
    servos = tuple(ServoConfig(ServoCalibration(c)) for c in range(16))
    hardware = HardwareConfig(
        servo_backend="pca9685",
        servos=servos,
        light="bh1750",
        light_address=0x23,
        led=type(HardwareConfig().led)(enabled=False),
    )
    return RobotConfig(name="bench16", marker_id=1, hardware=hardware)


def main() -> None:
    """Print both figures."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--spin-ms", type=float, default=0.3, help="spin before each deadline")
    args = parser.parse_args()

    config = robot16()
    hardware = open_hardware(config, mock=True, sleep=lambda s: None)
    core = RobotCore(config, make_learner(config))
    period = 1.0 / config.tick_rate_hz
    cpu: list[float] = []

    def step(t: float, late: float) -> None:
        start = time.thread_time()
        sensors: SensorReadings = hardware.read_sensors()
        out = core.tick(t, sensors)
        hardware.servos.command(out.targets_rad, period)
        cpu.append(time.thread_time() - start)

    busy = multiprocessing.Process(target=_busy, args=(time.monotonic() + args.seconds + 1,))
    busy.start()
    try:
        stats = RealTimeRunner(period, spin_s=args.spin_ms * 1e-3).run(step, args.seconds)
    finally:
        busy.join()
    steady = np.asarray(cpu[int(3 / period) :]) * 1e3  # after the 2 s ramp: all 16 servos move
    print(f"50 Hz loop for {args.seconds:.0f} s with a busy-loop process on the other core")
    print(
        f"  jitter p50 {stats.p50_s * 1e3:.3f} ms, p99 {stats.p99_s * 1e3:.3f} ms, "
        f"max {stats.max_s * 1e3:.3f} ms; overruns {stats.overruns}, ticks {stats.ticks}"
        f"  (target p99 <= 2 ms)"
    )
    print(
        f"  CPU per tick, 16 hinges, PCA9685 + MPU-6050 + BH1750 on MockSMBus: "
        f"mean {steady.mean():.3f} ms, p99 {np.percentile(steady, 99):.3f} ms  (target <= 1 ms)"
    )
    hardware.close()


if __name__ == "__main__":
    main()
