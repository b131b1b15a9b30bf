"""A robot flashed from its build pack can mate: the pack carries its genome, robot.toml names
it, the robot is called after the genome, reserved marker ids are refused and the light
sensor driver follows the body."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from firmware.config import load_config
from firmware.hal.pins import BH1750_ADDRESS, PCF8591_ADDRESS
from firmware.mating.agent import load_own_genome
from genome.formats import read_genome
from hardware.cad.dims import REFERENCE_MARKER_IDS
from production.cli import main
from production.pack import PackOptions, build_pack

WITH_LIGHT_SENSOR = (
    "0 CoreComponent Core 0\n"
    "\t0 ActiveHinge Hip 0\n"
    "\t\t0 FixedBrick Leg 0\n"
    "\t1 ActiveHinge Arm 0\n"
    "\t2 LightSensor Eye 0\n"
)


def test_the_packs_robot_toml_names_the_genome_inside_the_pack(tmp_path: Path) -> None:
    source = read_genome("spider9")
    build_pack(source, tmp_path / "pack", PackOptions(marker_id=5))
    config = load_config(tmp_path / "pack" / "robot.toml")
    assert config.mating.genome == (tmp_path / "pack" / "genome.json").resolve()
    assert load_own_genome(config) == source
    assert config.name == "spider9"
    # As install.sh lays it out: robot.toml and the genome side by side in /etc/tol-firmware.
    etc = tmp_path / "etc" / "tol-firmware"
    etc.mkdir(parents=True)
    for name in ("robot.toml", "genome.json"):
        shutil.copy(tmp_path / "pack" / name, etc / name)
    installed = load_config(etc / "robot.toml")
    assert installed.mating.genome == (etc / "genome.json").resolve()
    assert load_own_genome(installed) == source


def test_a_robot_is_named_after_its_genome_file(tmp_path: Path) -> None:
    genome_file = tmp_path / "walker3.txt"
    genome_file.write_text(WITH_LIGHT_SENSOR)
    assert main(["build", str(genome_file), "--out", str(tmp_path / "pack")]) == 0
    config = load_config(tmp_path / "pack" / "robot.toml")
    assert config.name == "walker3"
    # A genome without a name of its own is given the robot's in the pack, nothing else.
    assert load_own_genome(config) == replace(read_genome(genome_file), name="walker3")
    assert "walker3" in (tmp_path / "pack" / "assembly.html").read_text()
    # The genome's own name wins over the file's.
    named = tmp_path / "x.json"
    named.write_text((tmp_path / "pack" / "genome.json").read_text().replace("walker3", "kim"))
    assert main(["build", str(named), "--out", str(tmp_path / "named")]) == 0
    assert load_config(tmp_path / "named" / "robot.toml").name == "kim"


def test_a_genome_without_any_name_is_refused(tmp_path: Path) -> None:
    genome = replace(read_genome("snake5"), name=None)
    with pytest.raises(ValueError, match="no name"):
        build_pack(genome, tmp_path)
    assert build_pack(genome, tmp_path, PackOptions(name="s5")).plan.name == "s5"


@pytest.mark.parametrize("marker", REFERENCE_MARKER_IDS)
def test_reference_marker_ids_are_refused(
    marker: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["build", "snake5", "--out", str(tmp_path), "--marker", str(marker)]) == 1
    err = capsys.readouterr().err
    assert f"marker id {marker}" in err and "reference marker" in err
    assert not (tmp_path / "robot.toml").exists()


def test_the_light_driver_follows_the_body(tmp_path: Path) -> None:
    genome_file = tmp_path / "eye.txt"
    genome_file.write_text(WITH_LIGHT_SENSOR)
    build_pack(read_genome(genome_file), tmp_path / "eye", PackOptions(name="eye"))
    eye = load_config(tmp_path / "eye" / "robot.toml").hardware
    assert (eye.light, eye.light_address) == ("bh1750", BH1750_ADDRESS)
    blind = read_genome("spider9")
    build_pack(blind, tmp_path / "blind")
    hat = load_config(tmp_path / "blind" / "robot.toml").hardware
    assert (hat.light, hat.light_address) == ("pcf8591", PCF8591_ADDRESS)
    # The same body without the sensor: back to the hat's photocell.
    no_eye = tmp_path / "no-eye.txt"
    no_eye.write_text(WITH_LIGHT_SENSOR.replace("\t2 LightSensor Eye 0\n", ""))
    build_pack(read_genome(no_eye), tmp_path / "no-eye", PackOptions(name="no-eye"))
    assert load_config(tmp_path / "no-eye" / "robot.toml").hardware.light == "pcf8591"
