"""The firmware on the twin buses: IMU, light and servos through the real drivers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from firmware.hal.mpu6050 import STANDARD_GRAVITY
from genome.formats import read_zoo
from sim.scenarios import Driven, add_driven, brain_genome, robot_config
from sim.twin.controllers import FirmwareController
from sim.world.scene import ARENA_LEDS, World


def _firmware(world: World, name: str = "spider9", **overrides: object) -> Driven:
    genome = read_zoo(name)
    brain = brain_genome("sine", genome, np.random.default_rng(0))
    config = robot_config(genome, name, 3, brain=brain)
    if overrides:
        from firmware.config import config_for_body

        config = config_for_body(
            genome.body, name, 3, brain=config.brain, learner=config.learner, **overrides
        )
    return add_driven(world, genome, name, config, True, np.random.default_rng(0))


def _controller(driven: Driven) -> FirmwareController:
    assert driven.firmware is not None
    return driven.firmware


def test_the_imu_reads_gravity_at_rest_through_the_mpu6050_driver() -> None:
    with World() as world:
        driven = _firmware(world)
        hardware = _controller(driven).twin.hardware
        for _ in range(50):  # limp: the servos only start with the first tick
            world.step()
        twin = _controller(driven).twin
        robot = driven.robot
        _, rotation, velocity, angular = robot.core_motion()
        twin.chips.sense(rotation, velocity, angular, None)
        twin.chips.sense(rotation, velocity, angular, None)
        readings = hardware.read_sensors()
    assert readings.acceleration is not None and readings.rotation_rate is not None
    ax, ay, az = readings.acceleration
    assert az == pytest.approx(STANDARD_GRAVITY, abs=0.02)
    assert abs(ax) < 0.02 and abs(ay) < 0.02
    assert max(abs(w) for w in readings.rotation_rate) < 0.01


def test_the_imu_turns_with_the_core() -> None:
    with World() as world:
        driven = _firmware(world)
        twin = _controller(driven).twin
        tilt = math.radians(30.0)
        rotation = np.array(
            [
                [1.0, 0.0, 0.0],
                [0.0, math.cos(tilt), -math.sin(tilt)],
                [0.0, math.sin(tilt), math.cos(tilt)],
            ]
        )
        still = np.zeros(3)
        spin = np.array([0.0, 0.0, 1.0])
        twin.chips.sense(rotation, still, spin, None)
        readings = twin.hardware.read_sensors()
    assert readings.acceleration is not None and readings.rotation_rate is not None
    _, ay, az = readings.acceleration
    assert ay == pytest.approx(STANDARD_GRAVITY * math.sin(tilt), abs=0.02)
    assert az == pytest.approx(STANDARD_GRAVITY * math.cos(tilt), abs=0.02)
    _, wy, wz = readings.rotation_rate
    assert wy == pytest.approx(math.sin(tilt), abs=0.01)
    assert wz == pytest.approx(math.cos(tilt), abs=0.01)


@pytest.mark.parametrize("light", ["pcf8591", "bh1750"])
def test_the_light_level_rises_as_the_robot_approaches_the_leds(light: str) -> None:
    corner = np.array(ARENA_LEDS[0][:2])
    levels = []
    with World(arena=True) as world:
        driven = _firmware(world, light=light)
        hardware = _controller(driven).twin.hardware
        for distance in (2.0, 1.2, 0.6, 0.3, 0.1):
            x, y = corner - distance / math.sqrt(2)
            driven.robot.place(float(x), float(y), 0.0)
            for _ in range(15):  # the BH1750 needs 120-180 ms per measurement
                driven.tick(world.time)
                world.step()
            reading = hardware.read_sensors().light
            assert reading is not None
            levels.append(reading)
    assert levels == sorted(levels)
    assert levels[0] < 0.1
    assert levels[-1] > 0.85, "the mating corner should make a robot fertile"


@pytest.mark.parametrize("backend", ["pca9685", "pigpio"])
def test_servo_pulses_become_joint_targets(backend: str) -> None:
    with World() as world:
        driven = _firmware(world, servo_backend=backend)
        twin = _controller(driven).twin
        calibrations = twin.config.hardware.calibrations
        assert twin.config.hardware.servo_backend == backend
        for _ in range(200):  # past the ServoBank's ramp
            driven.tick(world.time)
            world.step()
        targets = twin.chips.servo_targets(twin.pi)
        commanded = twin.hardware.servos.positions
        angles = driven.robot.servo_angles()
    assert len(targets) == len(calibrations)
    for target, angle in zip(targets, commanded, strict=True):
        # PCA9685 counts are 4.9 us (about 0.3 degrees), pigpio rounds to 1 us.
        assert target == pytest.approx(angle, abs=0.01)
    assert np.max(np.abs(angles)) > 0.2, "the sine brain should bend the hinges"
