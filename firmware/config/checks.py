"""What no single field can say: the robot config's fields checked against each other."""

from __future__ import annotations

from typing import TYPE_CHECKING

from firmware.credentials.keys import PUBLIC_KEY_RE
from firmware.hal.pca9685 import CHANNELS as PCA9685_CHANNELS
from firmware.hal.pins import I2C1_GPIOS, USER_GPIO_RANGE

if TYPE_CHECKING:
    from firmware.config.model import RobotConfig

RGB = ("red", "green", "blue")


def config_problems(config: RobotConfig) -> list[str]:
    """Everything inconsistent across fields, each message naming its field."""
    problems = []
    hw = config.hardware
    if not config.name.strip():
        problems.append("name: must not be empty")
    if config.arena_public_key and PUBLIC_KEY_RE.fullmatch(config.arena_public_key) is None:
        problems.append(
            "arena_public_key: must be the arena's public key, 64 lower-case hex digits "
            "(`tol-arena keys` on the arena PC prints it)"
        )
    if not hw.servos:
        problems.append("hardware.servos: no servos (one [[hardware.servos]] per active hinge)")
    channels = [s.calibration.channel for s in hw.servos]
    for i, channel in enumerate(channels):
        where = f"hardware.servos[{i}].channel"
        if channels.index(channel) != i:
            problems.append(f"{where}: {channel} is used twice")
        elif hw.servo_backend == "pca9685" and channel >= PCA9685_CHANNELS:
            problems.append(f"{where}: {channel} is not a PCA9685 channel (0..15)")
    gpios: list[tuple[str, int]] = []
    if hw.servo_backend == "pigpio":
        gpios += [(f"hardware.servos[{i}].channel", c) for i, c in enumerate(channels)]
    if hw.led.enabled:
        gpios += [(f"hardware.led.{colour}", getattr(hw.led.pins, colour)) for colour in RGB]
    seen_gpio: dict[int, str] = {}
    for where, gpio in gpios:
        if gpio not in USER_GPIO_RANGE:
            problems.append(f"{where}: GPIO {gpio} is not a user GPIO (0..31)")
        elif gpio in I2C1_GPIOS:
            problems.append(f"{where}: GPIO {gpio} is an I2C-1 pin (SDA/SCL)")
        elif gpio in seen_gpio and (where + seen_gpio[gpio]).count(".channel") != 2:
            problems.append(f"{where}: GPIO {gpio} is also {seen_gpio[gpio]}")
        seen_gpio.setdefault(gpio, where)
    addresses = {"pca9685_address": hw.pca9685_address} if hw.servo_backend == "pca9685" else {}
    if hw.imu != "none":
        addresses["imu_address"] = hw.imu_address
    if hw.light != "none":
        addresses["light_address"] = hw.light_address
    seen: dict[int, str] = {}
    for name, address in addresses.items():
        if address in seen:
            problems.append(f"hardware.{name}: 0x{address:02x} is also hardware.{seen[address]}")
        seen[address] = name
    if hw.light == "pcf8591" and not 0x48 <= hw.light_address <= 0x4F:
        problems.append(
            f"hardware.light_address: 0x{hw.light_address:02x} is not a PCF8591 (0x48..0x4f)"
        )
    if config.learner.algorithm == "none" and not config.brain.params:
        problems.append("brain.params: a robot without a learner needs its whole brain genome here")
    if config.evaluation_time_s * config.tick_rate_hz < 2:
        problems.append("evaluation_time_s: shorter than two ticks")
    return problems
