"""robot.toml read into a RobotConfig; errors name the file, the field and, for syntax, the line.

`robot.toml: hardware.servos[2].channel: 5 is used twice`; relative paths in the file are
relative to its folder.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from firmware.config.fields import ABSENT, ConfigError, Table, read
from firmware.config.model import (
    I2C_ADDRESS,
    HardwareConfig,
    LedConfig,
    LedEntry,
    RobotConfig,
    ServoConfig,
    ServoEntry,
    config_problems,
)
from firmware.hal.pins import BH1750_ADDRESS

# Keys of earlier versions, refused with what replaced them: (table, key) -> message.
RETIRED_KEYS: dict[tuple[str, str], str] = {
    ("", "arena_key"): (
        "robots no longer share an arena key: each has its own key pair (paths.key, made "
        "by `tol-firmware keygen`) and pins arena_public_key; remove arena_key (see "
        "docs/security.md)"
    ),
}

_LINE = re.compile(r"\(at line (\d+), column (\d+)\)")


def _servos(hardware: Table) -> tuple[ServoConfig, ...]:
    servos = []
    for table in hardware.children_of("servos"):
        entry = read(ServoEntry, table)
        try:
            servos.append(entry.servo())
        except ValueError as error:
            raise table.fail(None, str(error)) from None
    return tuple(servos)


def _led(hardware: Table) -> LedConfig:
    return read(LedEntry, hardware.child("led")).led()


def _light_address(hardware: Table) -> Any:
    """The light sensor's address; by default the BH1750's when the light sensor is one."""
    bh1750 = hardware.data.get("light") == "bh1750"
    return hardware.value("light_address", I2C_ADDRESS, BH1750_ADDRESS if bh1750 else ABSENT)


def _hardware(top: Table) -> HardwareConfig:
    custom = {"servos": _servos, "led": _led, "light_address": _light_address}
    return read(HardwareConfig, top.child("hardware"), custom=custom, check_done=False)


def config_from_document(
    document: Mapping[str, Any], source: str, base_dir: Path | None = None
) -> RobotConfig:
    """A RobotConfig from parsed TOML, every field and their consistency checked."""
    top = Table(document, source, base=base_dir, retired=RETIRED_KEYS)
    config = read(RobotConfig, top, custom={"hardware": _hardware})
    problems = config_problems(config)
    if problems:
        raise ConfigError(f"{source}: " + f"; {source}: ".join(problems))
    return config


def parse_config(text: str, source: str = "<config>", base_dir: Path | None = None) -> RobotConfig:
    """A RobotConfig from TOML text; relative paths are taken relative to `base_dir` if given."""
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        match = _LINE.search(message)
        if match:
            message = _LINE.sub("", message).strip()
            raise ConfigError(f"{source}:{match.group(1)}: {message}") from None
        raise ConfigError(f"{source}: {message}") from None
    return config_from_document(document, source, base_dir)


def load_config(path: str | Path) -> RobotConfig:
    """Read and validate a robot config file; relative paths in it are relative to the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not UTF-8 text ({error.reason})") from None
    return parse_config(text, str(path), path.resolve().parent)
