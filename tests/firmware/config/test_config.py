"""Robot config: validation errors name file, field and line; exact dump/load round trips."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from firmware.config import (
    ConfigError,
    HardwareConfig,
    PathsConfig,
    RobotConfig,
    ServoConfig,
    config_for_body,
    dump_config,
    load_config,
    parse_config,
)
from firmware.hal.servo_calibration import ServoCalibration
from firmware.runtime.learners import make_learner
from tests.firmware.zoo_bodies import spider

MINIMAL = """
name = "spider9"
marker_id = 7

[hardware]
servo_backend = "pca9685"

[[hardware.servos]]
channel = 0

[[hardware.servos]]
channel = 1
inverted = true
trim_deg = 2.5
"""


def test_minimal_config_takes_the_thesis_defaults() -> None:
    config = parse_config(MINIMAL, "robot.toml")
    assert config.name == "spider9" and config.marker_id == 7
    assert config.evaluation_time_s == 30.0
    assert config.light_threshold == 0.85
    assert config.learner.algorithm == "rlpower"
    assert config.hinge_count == 2
    second = config.hardware.servos[1].calibration
    assert second.inverted and second.trim_rad == pytest.approx(math.radians(2.5))
    assert config.hardware.calibrations[0].pulse_at_zero_us == 1500.0


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (
            ("channel = 1\ninverted", "channel = 0\ninverted"),
            "hardware.servos[1].channel: 0 is used",
        ),
        (("channel = 1\n", 'channel = "one"\n'), "hardware.servos[1].channel: expected an integer"),
        (
            ('"pca9685"', '"servoblaster"'),
            "hardware.servo_backend: expected one of pigpio, pca9685, got 'servoblaster'",
        ),
        (("marker_id = 7", "marker_id = -1"), "marker_id: expected an integer >= 0, got -1"),
        (
            ("trim_deg = 2.5", "trim_deg = 2.5\ntrimm = 1"),
            "hardware.servos[1].trimm: unknown key",
        ),
        (("trim_deg = 2.5", "trim_deg = 50.0"), "hardware.servos[1]: servo channel 1: |trim_rad|"),
        (('name = "spider9"\n', ""), "robot.toml: name: missing"),
    ],
)
def test_errors_name_the_file_and_the_field(change: tuple[str, str], expected: str) -> None:
    text = MINIMAL.replace(*change)
    assert text != MINIMAL
    with pytest.raises(ConfigError) as error:
        parse_config(text, "robot.toml")
    assert expected in str(error.value)
    assert str(error.value).startswith("robot.toml")


def test_syntax_errors_name_the_line() -> None:
    with pytest.raises(ConfigError, match=r"^robot\.toml:6: "):
        parse_config(MINIMAL.replace('servo_backend = "pca9685"', "servo_backend = "), "robot.toml")


def test_pigpio_servo_on_an_i2c_or_led_pin_is_refused() -> None:
    text = MINIMAL.replace('"pca9685"', '"pigpio"').replace("channel = 1\n", "channel = 2\n")
    with pytest.raises(ConfigError, match=r"hardware.servos\[1\].channel: GPIO 2 is an I2C-1"):
        parse_config(text.replace("channel = 0", "channel = 17"), "robot.toml")
    with pytest.raises(ConfigError, match=r"hardware\.led\.red: GPIO 15 is also"):
        parse_config(
            text.replace("channel = 0", "channel = 15").replace("channel = 2", "channel = 18"),
            "robot.toml",
        )


def test_missing_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"nothere\.toml: cannot read"):
        load_config(tmp_path / "nothere.toml")


def test_relative_paths_are_relative_to_the_config_file(tmp_path: Path) -> None:
    (tmp_path / "robot.toml").write_text(MINIMAL + '\n[paths]\ncheckpoint = "state/cp.json"\n')
    config = load_config(tmp_path / "robot.toml")
    assert config.paths.checkpoint == tmp_path / "state" / "cp.json"


def test_dump_and_load_round_trip_exactly(tmp_path: Path) -> None:
    calibrations = [
        ServoCalibration(0, 810.0, 1490.0, 2230.0, inverted=False, trim_rad=0.0123456789),
        ServoCalibration(5, trim_rad=-math.radians(3.3), inverted=True),
    ]
    config = RobotConfig(
        name="gecko7",
        marker_id=3,
        hardware=HardwareConfig(
            servo_backend="pca9685",
            servos=tuple(ServoConfig(c, f"hinge{c.channel}") for c in calibrations),
            max_speed_rad_s=4.321,
            light="bh1750",
            light_address=0x23,
        ),
        arena_public_key="ab" * 32,
        paths=PathsConfig(key=tmp_path / "keys" / "robot.key"),
        evaluation_time_s=12.5,
    )
    path = tmp_path / "robot.toml"
    path.write_text(dump_config(config))
    assert load_config(path) == config
    from_text = parse_config(MINIMAL, "robot.toml", tmp_path)
    assert parse_config(dump_config(from_text), "again.toml", tmp_path) == from_text


def test_config_for_body_assigns_channels_depth_first() -> None:
    body = spider()
    config = config_for_body(body, "spider9", 4, arena_public_key="0" * 64, evaluation_time_s=20.0)
    hinges = [p.id for p in body.active_hinges()]
    assert [s.hinge for s in config.hardware.servos] == hinges
    assert [s.calibration.channel for s in config.hardware.servos] == list(range(len(hinges)))
    assert config.evaluation_time_s == 20.0 and config.arena_public_key == "0" * 64
    pigpio = config_for_body(body, "spider9", 4, servo_backend="pigpio")
    assert [s.calibration.channel for s in pigpio.hardware.servos] == [
        17,
        18,
        27,
        22,
        23,
        24,
        10,
        9,
    ]
    assert parse_config(dump_config(pigpio), "x.toml") == pigpio


def test_config_for_body_refuses_too_many_hinges_for_pigpio() -> None:
    with pytest.raises(ConfigError, match=r"at most 9.*pca9685"):
        config_for_body(spider(3), "spider13", 1, servo_backend="pigpio")
    with pytest.raises(ConfigError, match="unknown field"):
        config_for_body(spider(), "spider9", 1, colour="red")


def test_light_term_and_mate_wait_round_trip_and_default(tmp_path: Path) -> None:
    config = parse_config(MINIMAL, "robot.toml")
    assert config.fitness.light_term == "mean" and config.mating.wait_for_mate_s == 600.0
    assert config.mating.light_hysteresis == 0.05
    text = (
        MINIMAL
        + '\n[fitness]\nlight = 30.0\nlight_term = "gain"\n'
        + "[mating]\nwait_for_mate_s = 90\nlight_hysteresis = 0.1\n"
    )
    changed = parse_config(text, "robot.toml")
    assert changed.fitness.light_term == "gain" and changed.fitness.light == 30.0
    assert changed.mating.wait_for_mate_s == 90.0 and changed.mating.light_hysteresis == 0.1
    path = tmp_path / "robot.toml"
    path.write_text(dump_config(changed))
    assert load_config(path) == changed
    with pytest.raises(
        ConfigError, match=r"fitness\.light_term: expected one of mean, gain, got 'peak'"
    ):
        parse_config(MINIMAL + '\n[fitness]\nlight_term = "peak"\n', "robot.toml")
    with pytest.raises(
        ConfigError, match=r"mating\.wait_for_mate_s: expected a finite number >= 0, got -1"
    ):
        parse_config(MINIMAL + "\n[mating]\nwait_for_mate_s = -1\n", "robot.toml")


def test_the_gait_period_is_the_brain_s_and_reaches_the_learner(tmp_path: Path) -> None:
    config = parse_config(MINIMAL, "robot.toml")
    assert config.brain.gait_period_s == 4.0  # the 2016 robot's spline cycle
    first = make_learner(config)
    assert first is not None and first.ask()["period_s"] == 4.0
    changed = parse_config(MINIMAL + "\n[brain]\ngait_period_s = 5.0\n", "robot.toml")
    learner = make_learner(changed)
    assert learner is not None and learner.ask()["period_s"] == 5.0
    path = tmp_path / "robot.toml"
    path.write_text(dump_config(changed))
    assert load_config(path) == changed
    with pytest.raises(
        ConfigError, match=r"brain\.gait_period_s: expected a finite number > 0, got 0"
    ):
        parse_config(MINIMAL + "\n[brain]\ngait_period_s = 0\n", "robot.toml")
    twice = parse_config(MINIMAL + "\n[learner]\nparams = { period_s = 2.0 }\n", "robot.toml")
    with pytest.raises(ConfigError, match=r"learner\.params\.period_s: the gait period is"):
        make_learner(twice)


def test_a_shared_arena_key_is_refused_with_what_replaced_it() -> None:
    with pytest.raises(ConfigError, match="arena_key: robots no longer share an arena key"):
        parse_config('arena_key = "secret"\n' + MINIMAL, "robot.toml")


def test_the_arena_public_key_must_be_an_ed25519_key() -> None:
    with pytest.raises(ConfigError, match="arena_public_key: must be the arena's public key"):
        parse_config('arena_public_key = "abc"\n' + MINIMAL, "robot.toml")
