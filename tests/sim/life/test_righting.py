"""The operator rights a robot that lies on its back (sim.life.righting)."""

from __future__ import annotations

import math

import pybullet as pb

from genome.formats import read_genome
from sim.life.righting import Righter, tilt_deg
from sim.world.scene import World


def _run(world: World, righter: Righter, seconds: float) -> None:
    hz = world.settings.control_hz
    for tick in range(round(seconds * hz)):
        world.step()
        if (tick + 1) % hz == 0:
            righter.check(world.time)


def test_a_robot_on_its_back_is_set_upright_where_it_lay_and_an_upright_one_is_left_alone() -> None:
    with World(arena=True) as world:
        robot = world.add_robot(read_genome("spider9").body, "s", (1.0, 1.0), 0.5)
        righter = Righter(robot)
        _run(world, righter, 20.0)
        assert righter.history == []
        assert tilt_deg(robot) < 20.0
        position, orientation = pb.getBasePositionAndOrientation(
            robot.body_id, physicsClientId=world.client
        )
        flipped = pb.multiplyTransforms(
            (0, 0, 0), orientation, (0, 0, 0), pb.getQuaternionFromEuler((math.pi, 0, 0))
        )[1]
        lifted = (position[0], position[1], position[2] + 0.08)
        pb.resetBasePositionAndOrientation(
            robot.body_id, lifted, flipped, physicsClientId=world.client
        )
        _run(world, righter, 3.0)
        assert tilt_deg(robot) > 150.0  # it lies on its back
        assert righter.history == []  # not yet: the operator waits
        centre_before, _ = robot.core_frame()
        _run(world, righter, righter.delay_s)
        assert len(righter.history) == 1
        event = righter.history[0]
        assert event.tilt_deg > 150.0
        _run(world, righter, 2.0)
        centre, _ = robot.core_frame()
        assert tilt_deg(robot) < 20.0
        assert math.dist(centre[:2], centre_before[:2]) < 0.1
