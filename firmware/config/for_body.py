"""The config production ships with a robot built from a body: one servo per active hinge.

Channels go in depth-first hinge order, which is also the brain's output order and the wiring
table's.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from firmware.config.fields import ConfigError
from firmware.config.model import HardwareConfig, RobotConfig, ServoConfig, config_problems
from firmware.hal.pca9685 import CHANNELS as PCA9685_CHANNELS
from firmware.hal.pins import BH1750_ADDRESS, SERVO_GPIOS_2016
from firmware.hal.servo_calibration import ServoCalibration
from genome.body import Body
from genome.parts import PartType


def config_for_body(body: Body, name: str, marker_id: int, **overrides: Any) -> RobotConfig:
    """The config of a robot built from `body`: one servo per active hinge, depth-first.

    Channels: PCA9685 channels 0, 1, 2, ... (default backend), or with
    `servo_backend="pigpio"` the 2016 robot's GPIOs in order (at most 9 hinges). The light
    sensor follows the body: a LightSensor part is a BH1750 on the hat's light connector,
    without one the robot reads the hat's photocell (PCF8591).
    `overrides` set any other RobotConfig or HardwareConfig field by name.
    """
    hinges = body.active_hinges()
    hardware_fields = {f.name for f in dataclasses.fields(HardwareConfig)}
    robot_fields = {f.name for f in dataclasses.fields(RobotConfig)}
    unknown = sorted(set(overrides) - hardware_fields - robot_fields)
    if unknown:
        raise ConfigError(f"config_for_body: unknown field(s) {', '.join(unknown)}")
    hardware_overrides = {k: v for k, v in overrides.items() if k in hardware_fields}
    backend = hardware_overrides.get("servo_backend", HardwareConfig.servo_backend)
    if backend == "pigpio":
        available: tuple[int, ...] = SERVO_GPIOS_2016
    elif backend == "pca9685":
        available = tuple(range(PCA9685_CHANNELS))
    else:
        raise ConfigError(
            f"config_for_body: servo_backend {backend!r} is not one of pigpio, pca9685"
        )
    if len(hinges) > len(available):
        raise ConfigError(
            f"config_for_body: {name} has {len(hinges)} active hinges, the {backend} backend "
            f"drives at most {len(available)}"
            + (" (use servo_backend='pca9685')" if backend == "pigpio" else "")
        )
    if "servos" not in hardware_overrides:
        hardware_overrides["servos"] = tuple(
            ServoConfig(ServoCalibration(channel), part.id)
            for channel, part in zip(available, hinges, strict=False)
        )
    has_light_sensor = any(p.type is PartType.LIGHT_SENSOR for p in body.parts())
    light = hardware_overrides.setdefault("light", "bh1750" if has_light_sensor else "pcf8591")
    if light == "bh1750":
        hardware_overrides.setdefault("light_address", BH1750_ADDRESS)
    hardware = HardwareConfig(**hardware_overrides)
    robot_overrides = {k: v for k, v in overrides.items() if k in robot_fields and k != "hardware"}
    config = RobotConfig(name=name, marker_id=marker_id, hardware=hardware, **robot_overrides)
    problems = config_problems(config)
    if problems:
        raise ConfigError(f"config_for_body ({name}): " + "; ".join(problems))
    return config
