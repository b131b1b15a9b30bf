"""Servo calibrations saved into robot.toml in place: only the changed keys, in their place."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from firmware.config import ConfigError, ServoConfig, load_config, parse_config
from firmware.config_edit import save_servo_calibrations, updated_text
from firmware.hal.servo_calibration import ServoCalibration

HEAD = 'name = "r"\nmarker_id = 1\n[hardware]\nlight = "none"\nimu = "none"\n'
HEAD += "[hardware.led]\nenabled = false\n"


def _servos(text: str) -> list[ServoConfig]:
    return list(parse_config(text).hardware.servos)


def _with(
    servo: ServoConfig, trim_deg: float | None = None, inverted: bool | None = None
) -> ServoConfig:
    c = servo.calibration
    return ServoConfig(
        ServoCalibration(
            c.channel,
            inverted=c.inverted if inverted is None else inverted,
            trim_rad=c.trim_rad if trim_deg is None else math.radians(trim_deg),
        ),
        servo.hinge,
    )


def test_a_new_key_goes_after_the_tables_last_key_not_after_the_next_tables_comment() -> None:
    text = HEAD + "[[hardware.servos]]\nchannel = 0\n\n# knee\n[[hardware.servos]]\nchannel = 1\n"
    servos = _servos(text)
    new = updated_text(text, [_with(servos[0], trim_deg=1.25), servos[1]], "robot.toml")
    assert new == text.replace("channel = 0\n", "channel = 0\ntrim_deg = 1.25\n")


def test_inline_tables_and_unchanged_values_keep_their_spelling() -> None:
    text = 'name = "r"\nmarker_id = 1\n[hardware]\nlight = "none"\nimu = "none"\n'
    text += "servos = [{channel = 0, trim_deg = 2}, {channel = 1}]  # two\n"
    text += "[hardware.led]\nenabled = false\n"
    servos = _servos(text)
    assert updated_text(text, servos, "robot.toml") == text  # trim_deg = 2 stays an integer
    new = updated_text(text, [servos[0], _with(servos[1], inverted=True)], "robot.toml")
    assert "{channel = 0, trim_deg = 2}" in new and "  # two\n" in new
    assert [s.calibration.inverted for s in _servos(new)] == [False, True]


def test_trims_are_saved_to_a_thousandth_of_a_degree() -> None:
    text = HEAD + "[[hardware.servos]]\nchannel = 0\n"
    (servo,) = _servos(text)
    new = updated_text(text, [_with(servo, trim_deg=1 / 3)], "robot.toml")
    assert new.endswith("channel = 0\ntrim_deg = 0.333\n")


def test_a_file_with_other_servos_than_calibrated_is_not_overwritten(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_text(HEAD + "[[hardware.servos]]\nchannel = 0\n")
    (servo,) = load_config(path).hardware.servos
    with pytest.raises(ConfigError, match="the file has 1 servos now, calibrate changed 2"):
        save_servo_calibrations(path, [servo, _with(servo)])
    assert path.read_text() == HEAD + "[[hardware.servos]]\nchannel = 0\n"


def test_a_symlinked_config_stays_a_link_to_the_edited_file(tmp_path: Path) -> None:
    target = tmp_path / "spider9.toml"
    target.write_text(HEAD + "[[hardware.servos]]\nchannel = 0\n")
    link = tmp_path / "robot.toml"
    link.symlink_to(target.name)
    (servo,) = load_config(link).hardware.servos
    save_servo_calibrations(link, [_with(servo, trim_deg=-2.0)])
    assert link.is_symlink()
    assert target.read_text().endswith("channel = 0\ntrim_deg = -2.0\n")
