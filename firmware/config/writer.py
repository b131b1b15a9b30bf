"""A RobotConfig written as robot.toml (degrees, microseconds) that reads back equal."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import tomli_w

from firmware.atomic import write_text_atomic
from firmware.config.fields import document
from firmware.config.model import LedEntry, RobotConfig, ServoConfig, ServoEntry


def _servo_document(servo: ServoConfig) -> dict[str, Any]:
    entry = document(ServoEntry.of(servo))
    if not servo.hinge:
        del entry["hinge"]
    return entry


def config_document(config: RobotConfig) -> dict[str, Any]:
    """The config as a TOML-ready dict (the file's units: degrees, microseconds)."""
    result = document(config)
    hardware = result["hardware"]
    hardware["led"] = document(LedEntry.of(config.hardware.led))
    hardware["servos"] = [_servo_document(s) for s in config.hardware.servos]
    return result


def dump_config(config: RobotConfig) -> str:
    """TOML text that `parse_config`/`load_config` read back equal to `config`."""
    header = (
        f"# Robot config for {config.name} (marker {config.marker_id}); see docs/robot-setup.md\n"
    )
    return header + tomli_w.dumps(config_document(config))


def write_config(config: RobotConfig, path: str | Path) -> None:
    """Write a config file atomically (temp file, fsync, rename)."""
    write_text_atomic(Path(path), dump_config(config))
