"""Tracking accuracy on synthetic frames with known poses (distortion, blur, noise, light)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from arena.vision.calibration import Calibration
from arena.vision.detector import DetectorSettings, MarkerDetector
from arena.vision.locator import FloorLocator, expected_marker_px
from arena.vision.sources import Frame
from arena.vision.synthetic import (
    FrameRenderer,
    MarkerPose,
    SyntheticCamera,
    random_robot_poses,
)
from arena.vision.tracker import Tracker, TrackerSettings
from tests.arena.vision_helpers import angle_error, by_marker, floor_calibration, true_lens

HEIGHT = 0.055


@pytest.fixture(scope="module")
def renderer() -> FrameRenderer:
    return FrameRenderer(seed=11)


@pytest.fixture(scope="module")
def calibration(renderer: FrameRenderer) -> Calibration:
    return floor_calibration(renderer, true_lens(renderer))


def errors(
    renderer: FrameRenderer, tracker: Tracker, frames: int, seed: int
) -> tuple[list[float], list[float], int, int]:
    """Position errors (m), heading errors (rad), wrong ids and misses over random frames."""
    rng = np.random.default_rng(seed)
    positions: list[float] = []
    headings: list[float] = []
    wrong = missed = 0
    for index in range(frames):
        poses = random_robot_poses(rng, 10, height=HEIGHT, keep_out=renderer.references)
        frame = renderer.render(poses, rng)
        result = tracker.process(Frame(index, float(index), frame.image))
        truth = by_marker(poses)
        for pose in result.poses:
            if pose.marker not in truth:
                wrong += 1
                continue
            real = truth[pose.marker]
            positions.append(math.hypot(pose.x - real.x, pose.y - real.y))
            headings.append(angle_error(pose.heading, real.heading))
        missed += len(poses) - len(result.poses)
    return positions, headings, wrong, missed


def rms(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values) / len(values))


def test_floor_calibration_recovers_camera_place(calibration: Calibration) -> None:
    floor = calibration.require_floor()
    assert floor.height_source == "camera pose"
    assert floor.camera_height == pytest.approx(2.5, abs=0.01)
    assert floor.nadir == pytest.approx((1.5, 1.1), abs=0.005)
    assert floor.rms_m < 0.003
    assert [round(math.degrees(r.heading)) for r in floor.references] == [90] * 4


def test_positions_and_headings_across_the_arena(
    renderer: FrameRenderer, calibration: Calibration
) -> None:
    tracker = Tracker(calibration, TrackerSettings(marker_height=HEIGHT))
    positions, headings, wrong, missed = errors(renderer, tracker, 8, seed=1)
    assert wrong == 0
    assert missed == 0
    assert rms(positions) < 0.003
    assert max(positions) < 0.006
    assert math.degrees(rms(headings)) < 1.0


def test_full_frame_search_is_as_accurate(
    renderer: FrameRenderer, calibration: Calibration
) -> None:
    tracker = Tracker(calibration, TrackerSettings(marker_height=HEIGHT, scale=1.0))
    positions, headings, wrong, missed = errors(renderer, tracker, 2, seed=2)
    assert (wrong, missed) == (0, 0)
    assert rms(positions) < 0.003
    assert math.degrees(rms(headings)) < 1.0


def test_ignoring_the_marker_height_makes_errors_clearly_larger(
    renderer: FrameRenderer, calibration: Calibration
) -> None:
    corrected = Tracker(calibration, TrackerSettings(marker_height=HEIGHT))
    ignored = Tracker(calibration, TrackerSettings(marker_height=0.0))
    good, _, _, _ = errors(renderer, corrected, 2, seed=3)
    bad, _, _, _ = errors(renderer, ignored, 2, seed=3)
    # Off-centre markers are seen up to h/(H-h) * 1.8 m, about 40 mm, too far out.
    assert rms(bad) > 5 * rms(good)
    assert rms(bad) > 0.01


def test_heading_convention_quarter_turn_reads_plus_90_degrees(
    renderer: FrameRenderer, calibration: Calibration
) -> None:
    locator = FloorLocator(calibration)
    px = expected_marker_px(calibration, 0.07, HEIGHT)
    detector = MarkerDetector(DetectorSettings(marker_px=px, image_side=1920))
    readings = []
    for heading in (0.0, math.pi / 2, math.pi, -math.pi / 2):
        pose = MarkerPose(3, 1.2, 0.9, heading, HEIGHT)
        frame = renderer.render([pose], np.random.default_rng(4))
        sightings = [s for s in detector.detect(frame.image) if s.marker == 3]
        (found,) = locator.locate(sightings, HEIGHT)
        readings.append(found.heading)
    assert math.degrees(readings[0]) == pytest.approx(0.0, abs=1.0)
    assert math.degrees(angle_error(readings[1], readings[0])) == pytest.approx(90.0, abs=1.0)
    assert math.degrees(angle_error(readings[2], readings[0])) == pytest.approx(180.0, abs=1.0) or (
        math.degrees(angle_error(readings[2], readings[0])) == pytest.approx(-180.0, abs=1.0)
    )
    assert math.degrees(angle_error(readings[3], readings[0])) == pytest.approx(-90.0, abs=1.0)


def test_tilted_yawed_camera_gets_its_nadir_from_the_pose() -> None:
    camera = SyntheticCamera(tilt_x=0.04, tilt_y=-0.03, yaw=0.05, position=(1.45, 1.15, 2.4))
    renderer = FrameRenderer(camera=camera, seed=5)
    calibration = floor_calibration(renderer, true_lens(renderer))
    floor = calibration.require_floor()
    assert floor.camera_height == pytest.approx(2.4, abs=0.01)
    assert floor.nadir == pytest.approx((1.45, 1.15), abs=0.01)
    tracker = Tracker(calibration, TrackerSettings(marker_height=HEIGHT))
    positions, headings, wrong, missed = errors(renderer, tracker, 2, seed=6)
    assert (wrong, missed) == (0, 0)
    assert rms(positions) < 0.003
    assert math.degrees(rms(headings)) < 1.0


def test_markers_smaller_than_expected_switch_to_full_frame_search(
    renderer: FrameRenderer, calibration: Calibration
) -> None:
    # 50 mm markers where 140 mm ones are expected: the shrunk search cannot read them.
    settings = TrackerSettings(marker_height=HEIGHT, robot_marker_size=0.14)
    tracker = Tracker(calibration, settings)
    fast = tracker.detector
    rng = np.random.default_rng(8)
    poses = [MarkerPose(i, 0.6 + 0.5 * i, 1.0, 0.3 * i, HEIGHT, 0.05) for i in range(4)]
    frame = renderer.render(poses, rng)
    assert len([s for s in fast.detect(frame.image) if s.marker < 40]) < 4
    result = tracker.process(Frame(0, 0.0, frame.image))
    assert sorted(p.marker for p in result.poses) == [0, 1, 2, 3]
    assert tracker.detector is not fast
