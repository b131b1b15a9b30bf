"""`tol-firmware run | selftest | calibrate | watchdog | keygen` (also `python -m firmware`)."""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Protocol

import numpy as np

from firmware.config import ConfigError, RobotConfig, ServoConfig, load_config
from firmware.config_edit import TRIM_DECIMALS, save_servo_calibrations, why_not_saveable
from firmware.credentials import CredentialError, generate_key_file, load_key_if_present
from firmware.hal.buses import HalError, i2c_scan
from firmware.hal.servo_calibration import ServoCalibration
from firmware.hal.status_led import LifeLed
from firmware.runtime.hardware import RobotHardware, open_hardware
from firmware.runtime.logs import setup_logging
from firmware.runtime.service import BusFault, FirmwareRun, RunOptions
from firmware.runtime.servo_lock import ServoLock, servo_lock_path
from firmware.runtime.watchdog import Watchdog

SWEEP_SPEED_RAD_S = 0.5
TRIM_STEP_DEG = 1.0


class Answers(Protocol):
    """Where the operator's answers come from: stdin, or a test's stream."""

    def readline(self) -> str:
        """The next line with its newline; "" at the end of input."""
        ...


def _host_port(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    if not host or not (port.isascii() and port.isdigit()) or len(port) > 5:
        raise argparse.ArgumentTypeError(f"{text!r}: expected HOST:PORT")
    return host, int(port)


def _fault(text: str) -> BusFault:
    try:
        return BusFault.parse(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tol-firmware", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    def common(name: str, help_text: str) -> argparse.ArgumentParser:
        sub = commands.add_parser(name, help=help_text, description=help_text)
        sub.add_argument("--config", type=Path, required=True, help="the robot's robot.toml")
        sub.add_argument("--mock", action="store_true", help="emulated chips instead of buses")
        sub.add_argument(
            "--pigpiod", type=_host_port, help="pigpiod at HOST:PORT (overrides the config)"
        )
        return sub

    run = common("run", "run the robot: brain, learner, tracking, watchdog")
    run.add_argument("--duration", type=float, help="stop after this many seconds")
    run.add_argument("--record", type=Path, help="CSV of every servo command")
    run.add_argument(
        "--mock-fault",
        type=_fault,
        action="append",
        default=[],
        help="inject an I2C fault in --mock: stuck:START:END or nack:PROB:START:END",
    )
    run.add_argument(
        "--no-watchdog",
        action="store_true",
        help="do not start the watchdog process (when systemd runs tol-watchdog.service)",
    )
    selftest = common("selftest", "I2C scan, chip ids, light and IMU readings")
    selftest.add_argument(
        "--move",
        action="store_true",
        help="slow sweep, then hold the T pose (every hinge at 0) until Enter",
    )
    common("calibrate", "interactive per-servo trim, saved back to the config")
    keygen = commands.add_parser(
        "keygen",
        help="make the robot's key pair (paths.key, mode 0600) and print its public key",
        description="make the robot's key pair (paths.key, mode 0600) unless it has one, and "
        "print its public key and how to register it with the arena (docs/security.md)",
    )
    keygen.add_argument("--config", type=Path, required=True, help="the robot's robot.toml")
    watchdog = common("watchdog", "relax the servos when the firmware stops ticking")
    watchdog.add_argument("--exit-with", type=int, help="exit when this firmware pid is gone")
    return parser


def main(argv: Sequence[str] | None = None, inp: Answers | None = None) -> int:
    """Entry point; returns the exit status. `inp`: the operator's answers (default stdin)."""
    args = _parser().parse_args(argv)
    answers = sys.stdin if inp is None else inp
    try:
        config = load_config(args.config)
        if args.command == "run":
            with ServoLock.take(servo_lock_path(config), "run"):
                return _run(config, args)
        if args.command == "selftest":
            with ServoLock.take(servo_lock_path(config), "selftest"):
                return _selftest(config, args, answers, sys.stdout)
        if args.command == "calibrate":
            return _calibrate(config, args, answers, sys.stdout)
        if args.command == "keygen":
            return _keygen(config, sys.stdout)
        logger = setup_logging(config.paths.log.with_name("watchdog.log"))
        return Watchdog(config, logger, args.pigpiod, args.exit_with).run()
    except (ConfigError, HalError, CredentialError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2


def _keygen(config: RobotConfig, out: IO[str]) -> int:
    path = config.paths.key
    existing = load_key_if_present(path)
    key = existing if existing is not None else generate_key_file(path)
    print(f"{path}: {'the robot key already there' if existing else 'made a new key'}", file=out)
    print(f'public_key = "{key.public_hex}"', file=out)
    print(
        "register it on the arena PC, in arena.toml:\n"
        f'  [[robots]]\n  marker = {config.marker_id}\n  name = "{config.name}"\n'
        f'  public_key = "{key.public_hex}"\n'
        "or with the admin API: PUT /api/robots/"
        f'{config.marker_id} {{"name": "{config.name}", "public_key": "{key.public_hex}"}}',
        file=out,
    )
    if not config.arena_public_key:
        print(
            "then set arena_public_key in robot.toml to what `tol-arena keys` prints there",
            file=out,
        )
    return 0


def _run(config: RobotConfig, args: argparse.Namespace) -> int:
    logger = setup_logging(config.paths.log)
    options = RunOptions(
        mock=args.mock,
        pigpiod=args.pigpiod,
        duration_s=args.duration,
        record=args.record,
        faults=tuple(args.mock_fault),
        watchdog=not args.no_watchdog,
        config_path=args.config.resolve(),
    )
    return FirmwareRun(config, options, logger).run()


def _open(config: RobotConfig, args: argparse.Namespace) -> RobotHardware:
    return open_hardware(config, args.mock, args.pigpiod)


def _selftest(config: RobotConfig, args: argparse.Namespace, inp: Answers, out: IO[str]) -> int:
    hardware = _open(config, args)
    hw = config.hardware
    try:
        if hardware.smbus is not None:
            found = i2c_scan(hardware.smbus)
            listed = " ".join(f"0x{a:02x}" for a in found) or "nothing"
            print(f"I2C bus {hw.i2c_bus}: {listed}", file=out)
        if hw.servo_backend == "pca9685":
            print(f"PCA9685 at 0x{hw.pca9685_address:02x}: set up at 50 Hz", file=out)
        if hardware.imu is not None:
            sample = hardware.imu.read()
            a, g = sample.value.acceleration, sample.value.rotation_rate
            print(
                f"IMU {hardware.imu.chip.name} at 0x{hw.imu_address:02x}: "
                f"accel {a[0]:+.2f} {a[1]:+.2f} {a[2]:+.2f} m/s^2, "
                f"gyro {g[0]:+.3f} {g[1]:+.3f} {g[2]:+.3f} rad/s"
                + (" (STALE)" if sample.stale else ""),
                file=out,
            )
        if hardware.light is not None:
            light = hardware.light.read()
            print(
                f"light ({hw.light}) at 0x{hw.light_address:02x}: level {light.level:.3f}, "
                f"raw {light.raw:g}" + (" (STALE)" if light.stale else ""),
                file=out,
            )
        for state in (LifeLed.LEARNING, LifeLed.EVALUATING, LifeLed.FERTILE, LifeLed.MATING):
            hardware.show(state)
            time.sleep(0.0 if args.mock else 0.3)
        if hardware.led is not None:
            print("status LED: showed green, cyan, yellow, red", file=out)
        if args.move:
            _sweep(hardware, out)
            _hold_t_pose(hardware, inp, out)
        print("selftest passed", file=out)
        return 0
    finally:
        hardware.close()


def _sweep(hardware: RobotHardware, out: IO[str]) -> None:
    """Each servo slowly to its ends and back, then every hinge at 0 (the T pose)."""
    bank = hardware.servos
    tick = 0.02
    bank.park(None, tick)
    for i, calibration in enumerate(bank.calibrations):
        low, high = calibration.angle_limits_rad
        print(f"servo {i} (channel {calibration.channel}): sweep", file=out)
        for goal in (low, high, 0.0):
            while True:
                targets = bank.positions
                step = SWEEP_SPEED_RAD_S * tick
                targets[i] += float(np.clip(goal - targets[i], -step, step))
                bank.command(targets, tick)
                time.sleep(tick if hardware.mock is None else 0.0)
                if math.isclose(bank.positions[i], goal, abs_tol=1e-9):
                    break
    bank.park(None, tick)


def _hold_t_pose(hardware: RobotHardware, inp: Answers, out: IO[str]) -> None:
    """Hold every hinge at 0 until Enter (at once on end of input), then relax the servos."""
    print(
        "T pose: every hinge holds 0. Fit the horns and check alignment and inversion "
        "(docs/build-a-robot.md); press Enter to relax the servos > ",
        end="",
        file=out,
        flush=True,
    )
    if not inp.readline():
        print("(end of input)", file=out)
    hardware.relax()
    print("servos relaxed", file=out)


def _calibrate(config: RobotConfig, args: argparse.Namespace, inp: Answers, out: IO[str]) -> int:
    """Per servo: '+'/'-' trim by one degree, a number sets the trim (deg), Enter = next."""
    problem = why_not_saveable(args.config, f"tol-firmware calibrate --config {args.config}")
    if problem is not None:
        raise ConfigError(problem)
    with ServoLock.take(servo_lock_path(config), "calibrate"):
        servos = _calibrate_servos(config, args, inp, out)
    try:
        save_servo_calibrations(args.config, servos)
    except ConfigError:
        print("NOT saved; the calibration, to copy into the file by hand:", file=out)
        for i, servo in enumerate(servos):
            c = servo.calibration
            print(
                f"  hardware.servos[{i}]: trim_deg = "
                f"{round(math.degrees(c.trim_rad), TRIM_DECIMALS)}, "
                f"inverted = {str(c.inverted).lower()}",
                file=out,
            )
        raise
    print(f"saved {args.config}", file=out)
    return 0


def _calibrate_servos(
    config: RobotConfig, args: argparse.Namespace, inp: Answers, out: IO[str]
) -> list[ServoConfig]:
    """The interactive session; the servos as the operator left them."""
    hardware = _open(config, args)
    servos = list(config.hardware.servos)
    try:
        hardware.servos.park(None, 0.02)
        print(
            "Calibrate: each servo holds 0. '+'/'-' trim 1 degree, a number sets the trim "
            "in degrees, 'i' toggles inversion, Enter moves on, 'q' saves and quits.",
            file=out,
        )
        for i, servo in enumerate(servos):
            calibration = servo.calibration
            while True:
                print(
                    f"servo {i} (channel {calibration.channel}, {servo.hinge or 'hinge'}): "
                    f"trim {math.degrees(calibration.trim_rad):+.1f} deg"
                    f"{', inverted' if calibration.inverted else ''} > ",
                    end="",
                    file=out,
                    flush=True,
                )
                line = inp.readline()
                answer = line.strip()
                if not line or answer in ("", "q"):
                    break
                trim_deg = math.degrees(calibration.trim_rad)
                inverted = calibration.inverted
                if answer in ("+", "-"):
                    trim_deg += TRIM_STEP_DEG if answer == "+" else -TRIM_STEP_DEG
                elif answer == "i":
                    inverted = not inverted
                else:
                    try:
                        trim_deg = float(answer)
                    except ValueError:
                        print(f"  not understood: {answer!r}", file=out)
                        continue
                try:
                    calibration = _with(calibration, math.radians(trim_deg), inverted)
                except ValueError as error:
                    print(f"  {error}", file=out)
                    continue
                _hold_zero(hardware, calibration)
            servos[i] = ServoConfig(calibration, servo.hinge)
            if answer == "q" or not line:
                break
    finally:
        hardware.close()
    return servos


def _with(calibration: ServoCalibration, trim_rad: float, inverted: bool) -> ServoCalibration:
    return ServoCalibration(
        calibration.channel,
        calibration.pulse_at_minus_us,
        calibration.pulse_at_zero_us,
        calibration.pulse_at_plus_us,
        inverted,
        trim_rad,
        calibration.range_rad,
    )


def _hold_zero(hardware: RobotHardware, calibration: ServoCalibration) -> None:
    """Send the new calibration's zero pulse to one servo right away."""
    pulse = round(calibration.pulse_us(0.0))
    hardware.servos.backend.set_pulse_us(calibration.channel, pulse)
