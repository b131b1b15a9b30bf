"""The declared fields: one error form, finite numbers only, Literal choices, derived writer."""

from __future__ import annotations

import dataclasses
import math
import typing

import pytest

from firmware.config import (
    RobotConfig,
    ServoBackend,
    TrackingConfig,
    config_document,
    config_for_body,
    parse_config,
)
from firmware.config.fields import (
    Choice,
    ConfigError,
    Nested,
    Number,
    Table,
    Text,
    declare,
    document,
    read,
)
from tests.firmware.config.test_config import MINIMAL
from tests.firmware.zoo_bodies import spider


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (
            ("marker_id = 7", "marker_id = 7\nevaluation_time_s = inf"),
            "robot.toml: evaluation_time_s: expected a finite number > 0, got inf",
        ),
        (
            ("channel = 0", "channel = 0\npulse_at_zero_us = nan"),
            "robot.toml: hardware.servos[0].pulse_at_zero_us: expected a finite number, got nan",
        ),
        (
            ("trim_deg = 2.5", "trim_deg = -inf"),
            "robot.toml: hardware.servos[1].trim_deg: expected a finite number, got -inf",
        ),
    ],
)
def test_non_finite_numbers_are_refused_with_the_place_named(
    change: tuple[str, str], expected: str
) -> None:
    with pytest.raises(ConfigError) as error:
        parse_config(MINIMAL.replace(*change), "robot.toml")
    assert str(error.value) == expected


def test_missing_and_unknown_keys_read_the_same_everywhere() -> None:
    with pytest.raises(ConfigError, match=r"^robot\.toml: name: missing, expected a string$"):
        parse_config(MINIMAL.replace('name = "spider9"\n', ""), "robot.toml")
    with pytest.raises(ConfigError, match=r"^robot\.toml: mating\.prot: unknown key \(known here"):
        parse_config(MINIMAL + "\n[mating]\nprot = 1\n", "robot.toml")


def test_choices_are_the_literal_types_arguments() -> None:
    assert Choice.of(ServoBackend).options == typing.get_args(ServoBackend) == ("pigpio", "pca9685")
    with pytest.raises(ConfigError, match=r"^x: pick: expected one of a, b, got 3$"):
        read(_Choosy, Table({"pick": 3}, "x"))


@dataclasses.dataclass(frozen=True)
class _Choosy:
    pick: str = declare(Choice(("a", "b")), "a")


def test_the_writer_is_derived_from_the_declarations() -> None:
    assert document(TrackingConfig()) == {
        "url": TrackingConfig().url,
        "timeout_s": 2.0,
        "retries": 3,
    }
    config = config_for_body(spider(), "spider9", 4)
    file = config_document(config)
    assert file["hardware"]["max_speed_deg_s"] == pytest.approx(
        math.degrees(config.hardware.max_speed_rad_s)
    )
    assert "max_speed_rad_s" not in file["hardware"]
    assert "genome" not in file["mating"]  # None is left out, and reads back as None
    declared = {f.name for f in dataclasses.fields(RobotConfig)}
    assert set(file) == declared


def test_a_nested_kind_reads_a_bare_table_as_its_dataclass() -> None:
    tracking = Nested(TrackingConfig).parse({"url": "http://arena.test:1", "retries": 0})
    assert tracking == TrackingConfig("http://arena.test:1", 2.0, 0)
    with pytest.raises(ValueError, match=r"^retries: expected an integer in 0\.\.20, got 99$"):
        Nested(TrackingConfig).parse({"retries": 99})
    with pytest.raises(ValueError, match=r"^expected a table, got 7$"):
        Nested(TrackingConfig).parse(7)


def test_a_kind_checks_a_bare_value_in_the_same_words() -> None:
    with pytest.raises(ValueError, match=r"^expected a finite number in 0\.\.1, got inf$"):
        Number(0.0, 1.0).parse(math.inf)
    with pytest.raises(ValueError, match=r"^expected at most 3 characters, got 5$"):
        Text(max_length=3).parse("abcde")
