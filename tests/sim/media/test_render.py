"""Overhead frames: the arena's real ArUco pipeline reads the twin's markers back."""

from __future__ import annotations

import math

import numpy as np
import pytest

from arena.vision.detector import MarkerDetector
from arena.vision.locator import FloorLocator
from arena.vision.tracker import CORE_HEIGHT
from genome.formats import read_zoo
from sim.media.render import chase_frame, exact_calibration, overhead_frame
from sim.world.scene import World


def test_the_aruco_pipeline_finds_every_robot_where_it_is() -> None:
    genome = read_zoo("spider9")
    poses = [(0.5, 0.5, 0.3), (1.6, 1.2, 2.0), (2.5, 0.7, -1.2)]
    with World(arena=True, visuals="boxes") as world:
        robots = [
            world.add_robot(genome.body, f"s{i}", (x, y), h, 10 + i)
            for i, (x, y, h) in enumerate(poses)
        ]
        for _ in range(25):
            world.step()
        frame, camera = overhead_frame(world)
        truth = {r.marker: r.fix(world.time) for r in robots}
    calibration = exact_calibration(camera)
    bgr = np.ascontiguousarray(frame[:, :, ::-1])
    sightings = MarkerDetector().detect(bgr)
    located = FloorLocator(calibration).locate(sightings, CORE_HEIGHT)
    assert sorted(p.marker for p in located) == sorted(truth)
    for pose in located:
        fix = truth[pose.marker]
        assert math.hypot(pose.x - fix.x, pose.y - fix.y) < 0.02
        error = abs(math.remainder(pose.heading - fix.heading, math.tau))
        assert error < math.radians(3.0)


def test_a_chase_view_shows_the_robot() -> None:
    with World(visuals="cad") as world:
        robot = world.add_robot(read_zoo("gecko7").body, "gecko7")
        image = chase_frame(world, robot, 160, 120)
    assert image.shape == (120, 160, 3)
    centre = image[40:80, 50:110].reshape(-1, 3).astype(float)
    # The gecko is coloured (green), the floor grey: the middle of the view is saturated.
    assert (centre.max(axis=1) - centre.min(axis=1)).max() > 60
    assert image.std() > 5


@pytest.mark.parametrize("visuals", ["none", "bogus"])
def test_visuals_are_checked(visuals: str) -> None:
    if visuals == "none":
        with World(visuals=visuals) as world:
            world.add_robot(read_zoo("snake5").body, "snake5")
        return
    with World(visuals="none") as world, pytest.raises(ValueError, match="visuals"):
        from sim.body.builder import build_body
        from sim.body.layout import body_layout

        build_body(
            body_layout(read_zoo("snake5").body), world.client, world.settings, visuals="bogus"
        )
