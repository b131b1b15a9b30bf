"""Plausibility figures: resting, falling, skating and a hinge forced past its limit."""

from __future__ import annotations

import math

import pybullet as pb
import pytest

from genome.formats import read_zoo
from sim.twin.plausibility import PlausibilityMonitor
from sim.world.robot import SimRobot
from sim.world.scene import World


def _settled(world: World) -> tuple[SimRobot, PlausibilityMonitor]:
    robot = world.add_robot(read_zoo("spider9").body, "spider9")
    monitor = world.plausibility_monitor(robot)
    for _ in range(50):
        robot.set_targets([0.0] * robot.hinge_count)
        world.step()
        monitor.sample()
    monitor.take()
    return robot, monitor


def test_a_robot_at_rest_is_plausible() -> None:
    with World() as world:
        robot, monitor = _settled(world)
        for _ in range(50):
            robot.set_targets([0.0] * robot.hinge_count)
            world.step()
            monitor.sample()
        figures = monitor.take()
    assert figures.airborne_fraction == 0.0
    assert figures.slip_fraction < 0.05
    assert figures.max_overshoot_deg < 1.0
    assert 0.02 < figures.max_core_height_m < 0.15


def test_a_dropped_robot_is_airborne_and_high() -> None:
    with World() as world:
        robot, monitor = _settled(world)
        position, orientation = pb.getBasePositionAndOrientation(
            robot.body_id, physicsClientId=world.client
        )
        lifted = (position[0], position[1], position[2] + 0.5)
        pb.resetBasePositionAndOrientation(
            robot.body_id, lifted, orientation, physicsClientId=world.client
        )
        for _ in range(50):
            world.step()
            monitor.sample()
        figures = monitor.take()
    # A fall of 0.5 m takes 0.32 s: 16 of the 50 ticks in the air.
    assert figures.airborne_fraction == pytest.approx(16 / 50, abs=2 / 50)
    assert figures.max_core_height_m > 0.5


def test_a_skating_robot_slides() -> None:
    with World() as world:
        robot, monitor = _settled(world)
        pb.resetBaseVelocity(
            robot.body_id, (1.0, 0.0, 0.0), (0, 0, 0), physicsClientId=world.client
        )
        for _ in range(3):
            world.step()
            monitor.sample()
        figures = monitor.take()
    assert figures.slip_fraction > 0.8


def test_a_hinge_forced_past_its_limit_is_seen() -> None:
    with World() as world:
        robot, monitor = _settled(world)
        joint = robot.active_joints[0]
        _, high = robot.joint_limits[robot.all_joints.index(joint)]
        pb.resetJointState(
            robot.body_id, joint, high + math.radians(12.0), physicsClientId=world.client
        )
        monitor.sample()
        figures = monitor.take()
    assert figures.max_overshoot_deg == pytest.approx(12.0, abs=0.01)
