"""Trails and fitness: noise, known trajectories, and eq. 3.1 / 6.5 against hand-worked values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from arena.server.trails import Trail, TrailParams, angle_between, directed_fitness
from arena.vision.pose_filter import Fix

EXACT = TrailParams(smoothing_s=0.0, deadband_m=0.0)


def feed(trail: Trail, points: list[tuple[float, float, float]], heading: float = 0.0) -> None:
    for t, x, y in points:
        trail.add(Fix(1, x, y, heading, t))


def test_still_robot_with_camera_noise_accumulates_no_path() -> None:
    rng = np.random.default_rng(6)
    trail = Trail(TrailParams(), 0.0)
    for i in range(30 * 120):  # two minutes at 30 Hz, sigma 3 mm per axis
        x, y = 1.5 + rng.normal(0.0, 0.003), 1.1 + rng.normal(0.0, 0.003)
        trail.add(Fix(1, x, y, 0.3 + rng.normal(0.0, 0.01), i / 30.0))
    report = trail.report(120.0)
    assert report.path == 0.0
    assert report.displacement < 0.005
    assert report.online.path == 0.0


def test_still_robot_ignores_a_single_wild_fix() -> None:
    rng = np.random.default_rng(7)
    trail = Trail(TrailParams(), 0.0)
    for i in range(300):
        x, y = 1.0 + rng.normal(0.0, 0.002), 1.0 + rng.normal(0.0, 0.002)
        if i == 150:
            x, y = 2.0, 0.2  # a misdetection half the arena away
        trail.add(Fix(1, x, y, 0.0, i / 30.0))
    assert trail.report(10.0).path == 0.0


def test_known_trajectory_gives_displacement_and_path_within_two_percent() -> None:
    rng = np.random.default_rng(8)
    radius, straight, speed = 0.8, 0.5, 0.04
    arc = math.pi / 2 * radius
    total = arc + straight
    trail = Trail(TrailParams(), 0.0)
    duration = total / speed
    n = int(duration * 30)
    for i in range(n + 1):
        s = total * i / n
        if s <= arc:  # quarter circle around (0.5, 1.3) from (1.3, 1.3) to (0.5, 2.1)
            a = s / radius
            x, y = 0.5 + radius * math.cos(a), 1.3 + radius * math.sin(a)
        else:  # then straight on in -x
            x, y = 0.5 - (s - arc), 2.1
        trail.add(Fix(1, x + rng.normal(0, 0.002), y + rng.normal(0, 0.002), 0.0, i / 30.0))
    report = trail.report(duration)
    expected_displacement = math.hypot(1.3 - 0.0, 1.3 - 2.1)
    assert report.path == pytest.approx(total, rel=0.02)
    assert report.displacement == pytest.approx(expected_displacement, rel=0.02)
    assert report.duration == pytest.approx(duration)
    assert report.speed == pytest.approx(expected_displacement / duration, rel=0.02)


def test_start_restarts_the_window_from_the_current_position() -> None:
    trail = Trail(EXACT, 0.0)
    feed(trail, [(t, 0.1 * t, 0.0) for t in range(6)])  # 0.5 m along x
    trail.start(5.0)
    feed(trail, [(5.0 + t, 0.5, 0.1 * t) for t in range(1, 4)])  # 0.3 m along y
    report = trail.report(8.0)
    assert report.start == 5.0
    assert report.duration == 3.0
    assert report.path == pytest.approx(0.3)
    assert report.displacement == pytest.approx(0.3)
    assert trail.points()[0][1:] == (0.5, 0.0)


def test_online_fitness_v_plus_5s_over_the_last_12_seconds() -> None:
    trail = Trail(EXACT, 0.0)
    # 0.3 m along +x in 6 s, 0.4 m along +y in the next 6 s, then 6 s standing still.
    points = [(t * 0.5, 0.025 * t, 0.0) for t in range(13)]
    points += [(6.0 + t * 0.5, 0.3, 0.0333333333333 * t) for t in range(1, 13)]
    points += [(12.0 + t * 0.5, 0.3, 0.4) for t in range(1, 13)]
    feed(trail, points)
    # At t = 12: v = 0.3 + 0.4 = 0.7, s = |(0.3, 0.4)| = 0.5, f = 0.7 + 5 * 0.5 = 3.2.
    at12 = Trail(EXACT, 0.0)
    feed(at12, [p for p in points if p[0] <= 12.0])
    online = at12.online(12.0)
    assert online.path == pytest.approx(0.7, abs=1e-9)
    assert online.displacement == pytest.approx(0.5, abs=1e-9)
    assert online.fitness == pytest.approx(3.2, abs=1e-9)
    # At t = 18 the window [6, 18] holds only the y leg: v = 0.4, s = 0.4, f = 2.4.
    online = trail.online(18.0)
    assert online.fitness == pytest.approx(2.4, abs=1e-9)
    assert online.window == pytest.approx(12.0)
    # At t = 15 the window [3, 15] starts halfway along x: v = 0.15 + 0.4, s = |(0.15, 0.4)|.
    at15 = Trail(EXACT, 0.0)
    feed(at15, [p for p in points if p[0] <= 15.0])
    online = at15.online(15.0)
    assert online.fitness == pytest.approx(0.55 + 5 * math.hypot(0.15, 0.4), abs=1e-9)


def test_online_fitness_is_zero_once_the_robot_has_been_unseen_for_a_whole_window() -> None:
    trail = Trail(EXACT, 0.0)
    feed(trail, [(0.0, 0.0, 0.0), (1.0, 0.1, 0.0)])
    assert trail.online(1.0).fitness == pytest.approx(0.1 + 0.5)
    assert trail.online(20.0).fitness == 0.0


def test_directed_fitness_eq_6_5_by_hand() -> None:
    trail = Trail(EXACT, 0.0)
    feed(trail, [(0.0, 0.0, 0.0), (1.0, 0.3, 0.0), (2.0, 0.3, 0.4)])  # path 0.7, end (0.3, 0.4)
    # Target along +x: delta = atan2(0.4, 0.3) = 0.927295; projection = 0.3; penalty = 0.004;
    # fitness = 0.3 / 0.7 * (0.3 / 1.927295 - 0.004) = 0.428571 * 0.151660 = 0.064997.
    ahead = trail.directed(0.0)
    assert ahead is not None
    assert ahead.delta == pytest.approx(0.927295, abs=1e-6)
    assert ahead.projection == pytest.approx(0.3)
    assert ahead.penalty == pytest.approx(0.004)
    assert ahead.fitness == pytest.approx(0.064997, abs=1e-6)
    # Target along -x: delta = pi - 0.927295 = 2.214297 > pi/2, so the projection is -0.3;
    # fitness = 0.3 / 0.7 * (-0.3 / 3.214297 - 0.004) = 0.428571 * -0.097333 = -0.041714.
    behind = trail.directed(math.pi)
    assert behind is not None
    assert behind.projection == pytest.approx(-0.3)
    assert behind.fitness == pytest.approx(-0.041714, abs=1e-6)


def test_directed_fitness_along_the_target_line_is_displacement_over_one() -> None:
    # Straight along 30 degrees for 0.5 m: delta 0, penalty 0, fitness = 0.5 / 0.5 * 0.5 / 1.
    end = (0.5 * math.cos(math.pi / 6), 0.5 * math.sin(math.pi / 6))
    result = directed_fitness((0.0, 0.0), end, 0.5, math.radians(30.0))
    assert result.delta == pytest.approx(0.0, abs=1e-9)
    assert result.penalty == pytest.approx(0.0, abs=1e-12)
    assert result.fitness == pytest.approx(0.5, rel=1e-6)


def test_directed_fitness_never_divides_by_a_path_shorter_than_the_displacement() -> None:
    result = directed_fitness((0.0, 0.0), (0.008, 0.0), 0.0, 0.0)  # moved inside the deadband
    assert result.fitness == pytest.approx(0.008, rel=1e-6)


def test_angle_between_takes_the_smallest_angle() -> None:
    assert angle_between(math.radians(350), math.radians(10)) == pytest.approx(math.radians(20))
    assert angle_between(-math.pi, math.pi) == pytest.approx(0.0, abs=1e-12)
    assert angle_between(0.0, 3 * math.pi / 2) == pytest.approx(math.pi / 2)


def test_out_of_order_fixes_are_ignored() -> None:
    trail = Trail(EXACT, 0.0)
    assert trail.add(Fix(1, 0.0, 0.0, 0.0, 1.0)) is not None
    assert trail.add(Fix(1, 5.0, 5.0, 0.0, 0.5)) is None
    assert trail.report(1.0).path == 0.0


def test_a_restored_trail_reports_the_same_and_continues() -> None:
    trail = Trail(TrailParams(), 0.0)
    feed(trail, [(i / 10, 0.01 * i, 0.0) for i in range(50)])
    again = Trail.restore(TrailParams(), trail.state())
    assert again.report(5.0) == trail.report(5.0)
    feed(trail, [(5.0 + i / 10, 0.49 + 0.01 * i, 0.0) for i in range(1, 20)])
    feed(again, [(5.0 + i / 10, 0.49 + 0.01 * i, 0.0) for i in range(1, 20)])
    assert again.report(7.0).path == pytest.approx(trail.report(7.0).path, abs=0.011)


def test_bad_parameters_are_refused_with_their_name() -> None:
    with pytest.raises(ValueError, match="deadband_m"):
        TrailParams(deadband_m=math.nan)
    with pytest.raises(ValueError, match="online_window_s"):
        TrailParams(online_window_s=0.0)


def test_a_window_without_fixes_of_its_own_or_with_a_jump_is_invalid() -> None:
    trail = Trail(EXACT, 0.0)
    feed(trail, [(t, 0.01 * t, 0.0) for t in range(6)])
    assert trail.report(5.0).valid  # walked 5 cm in 5 s
    trail.start(10.0)  # no fix since: the old ones are not this window's
    stale = trail.report(10.011)
    assert not stale.valid and stale.reason == "no fix of the robot since the window started"
    # A late fix 1 m away 11 ms into the window: 94 m/s is a tracking jump, not a walk.
    trail.add(Fix(1, 1.04, 0.0, 0.0, 10.011))
    jump = trail.report(10.011)
    assert not jump.valid and jump.reason is not None and "tracking jump" in jump.reason
    assert jump.speed > 50.0


def test_the_api_reports_an_invalid_window_and_the_robot_learns_nothing_from_it() -> None:
    from arena.server.api.payloads import fitness_json
    from firmware.tracking import measurement_from_json

    trail = Trail(EXACT, 0.0)
    trail.start(1.0)
    body = fitness_json(trail.report(1.5))
    assert body["valid"] is False and "no fix" in body["reason"]
    assert measurement_from_json(body) is None
