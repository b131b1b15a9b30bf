"""Servo calibrations saved into an existing robot.toml in place, the rest as the user wrote it.

`calibrate` changes only the `trim_deg` and `inverted` of the servos it changed, through
tomlkit, so comments, order and layout stay; the file is replaced atomically with its owner and
mode kept (firmware.atomic). `why_not_saveable` says before a session starts when the save could
not work (a folder the user may not write in, a file owned by someone else) and how to fix it.
"""

from __future__ import annotations

import math
import os
import pwd
from collections.abc import Sequence
from pathlib import Path

import tomlkit
from tomlkit.items import AoT, Array, InlineTable, Table

from firmware.atomic import rewrite_text_in_place
from firmware.config import ConfigError, ServoConfig, parse_config

TRIM_DECIMALS = 3  # trims are saved to 0.001 degree


def _user_name(uid: int) -> str:
    try:
        return pwd.getpwuid(uid).pw_name
    except KeyError:
        return str(uid)


def why_not_saveable(path: Path, command: str) -> str | None:
    """Why this process could not save `path` in place (None: it can), with the fix.

    `command` is the command line to repeat with sudo.
    """
    target = path.resolve()
    folder = target.parent
    me = _user_name(os.geteuid())
    if not os.access(folder, os.W_OK | os.X_OK, effective_ids=True):
        return (
            f"cannot save {target}: its folder {folder} is not writable by {me} (the file is "
            f"replaced atomically through a temp file there). Fix: `sudo chown {me} {folder}` "
            f"(firmware/deploy/install.sh does this for /etc/tol-firmware), or `sudo {command}`"
        )
    if os.geteuid() == 0:
        return None
    info = target.stat()
    if info.st_uid != os.geteuid() or info.st_gid not in {os.getegid(), *os.getgroups()}:
        owner = f"{_user_name(info.st_uid)}:{info.st_gid}"
        return (
            f"cannot save {target} keeping its owner {owner} as {me}: run `sudo {command}` "
            f"or `sudo chown {me} {target}`"
        )
    return None


def _set(table: Table | InlineTable, key: str, value: float | bool) -> None:
    """Set a key; a new one goes right after the table's last key (not after its comments)."""
    if key in table or isinstance(table, InlineTable) or not table:
        table[key] = value
        return
    # A key appended to a [[table]] lands after the comments that end it (they introduce the
    # next table); tomlkit has no public insert: Container._insert_after (private) does it.
    last = list(table.keys())[-1]
    table.value._insert_after(last, key, tomlkit.item(value))


def _servo_tables(document: tomlkit.TOMLDocument, source: str) -> list[Table | InlineTable]:
    hardware = document.get("hardware")
    servos = None if hardware is None else hardware.get("servos")
    if not isinstance(servos, AoT | Array) or not all(
        isinstance(t, Table | InlineTable) for t in servos
    ):
        raise ConfigError(f"{source}: hardware.servos: not an array of tables to save into")
    return list(servos)


def updated_text(text: str, servos: Sequence[ServoConfig], source: str) -> str:
    """`text` with each servo's trim and inversion set where they differ from it."""
    base_dir = Path(source).resolve().parent
    before = parse_config(text, source, base_dir).hardware.servos
    if len(before) != len(servos):
        raise ConfigError(
            f"{source}: hardware.servos: the file has {len(before)} servos now, "
            f"calibrate changed {len(servos)}"
        )
    document = tomlkit.parse(text)
    tables = _servo_tables(document, source)
    expected = []
    for table, old, new in zip(tables, before, servos, strict=True):
        o, n = old.calibration, new.calibration
        trim_rad = o.trim_rad
        if n.trim_rad != o.trim_rad:
            trim_deg = round(math.degrees(n.trim_rad), TRIM_DECIMALS)
            _set(table, "trim_deg", trim_deg)
            trim_rad = math.radians(trim_deg)
        if n.inverted != o.inverted:
            _set(table, "inverted", n.inverted)
        expected.append((trim_rad, n.inverted))
    result = tomlkit.dumps(document)
    after = parse_config(result, source, base_dir).hardware.servos
    if [(s.calibration.trim_rad, s.calibration.inverted) for s in after] != expected:
        raise ConfigError(f"{source}: the edited file does not read back as calibrated")
    return result


def save_servo_calibrations(path: Path, servos: Sequence[ServoConfig]) -> None:
    """Write new trims and inversions into the config file at `path`, in place."""
    try:
        text = path.read_text(encoding="utf-8")
        rewrite_text_in_place(path, updated_text(text, servos, str(path)))
    except OSError as error:
        raise ConfigError(f"{path}: cannot save: {error.strerror or error}") from None
