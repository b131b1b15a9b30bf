"""Heading phases: a gait learned for a direction the repertoire cannot walk (ch. 6)."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from firmware.brains.spline import SplinePolicy, time_reversed
from firmware.config import NavigationConfig
from firmware.learning.base import Learner
from firmware.learning.rlpower import RLPower
from firmware.navigation.arena_view import ArenaView
from firmware.navigation.headings import gap_bearing, heading_reward
from firmware.navigation.navigator import Navigator
from firmware.navigation.planner import PlannerSettings
from firmware.navigation.pose import Pose, Twist
from firmware.navigation.repertoire import Repertoire

BACK = {"kind": "spline", "period_s": 4.0, "points": [[0.2, 0.8, 0.5], [0.5, 0.1, 0.9]]}
AHEAD = time_reversed(BACK)


def test_the_reward_is_the_speed_along_the_heading_in_the_start_frame_to_the_sixth() -> None:
    start = Pose(1.0, 1.0, math.pi / 2)  # facing +y: its left is -x
    left = Pose(0.7, 1.0, 0.3)  # 0.3 m to its left in 30 s: 1 cm/s
    assert heading_reward(start, left, 30.0, math.pi / 2) == pytest.approx(1.0)
    assert heading_reward(start, left, 15.0, math.pi / 2) == pytest.approx(2.0**6)
    assert heading_reward(start, left, 30.0, -math.pi / 2) == 0.0  # the other way: nothing
    diagonal = heading_reward(start, left, 30.0, math.pi / 4)  # 45 deg off: cos 45 of it
    assert diagonal == pytest.approx(math.cos(math.pi / 4) ** 6)


def _one_axis() -> Repertoire:
    """A spider's: it walks backwards and (played backwards) forwards, and barely turns."""
    repertoire = Repertoire(10)
    repertoire.add(BACK, Twist(-0.003, 0.0, math.radians(0.01)), 30.0)
    repertoire.add(AHEAD, Twist(0.003, 0.0, -math.radians(0.01)), 30.0, origin="reversed")
    return repertoire


def test_a_target_off_the_axis_its_gaits_walk_is_a_gap_and_on_it_is_not() -> None:
    repertoire, settings = _one_axis(), PlannerSettings()
    pose = Pose(0.0, 0.0, math.pi)  # facing -x
    assert gap_bearing(repertoire, pose, -2.0, 0.0, settings) is None  # straight ahead
    assert gap_bearing(repertoire, pose, 2.0, 0.0, settings) is None  # behind: walks back
    left = gap_bearing(repertoire, pose, 0.0, -2.0, settings)  # -y is its left
    assert left == pytest.approx(math.pi / 2)
    slightly = gap_bearing(repertoire, pose, -2.0, -0.5, settings)  # 14 deg off: walks it
    assert slightly is None


def _learners(log: list[int]) -> Any:
    def make(number: int, state: dict[str, Any] | None, initial: dict[str, Any] | None) -> Learner:
        log.append(number)
        if state is not None:
            return RLPower.from_state(state)
        start = None if initial is None else SplinePolicy.from_json(initial)
        return RLPower(2, 100 + number, initial=start)

    return make


def test_a_robot_that_cannot_walk_towards_the_target_learns_that_heading() -> None:
    settings = NavigationConfig(learn_windows=1, reversals=0, headings=1, heading_windows=2)
    made: list[int] = []
    navigator = Navigator(settings, 4.0, 30.0, heading_learners=_learners(made))
    navigator.first(BACK)
    navigator.see(ArenaView((0.0, 2.0), (3.0, 2.2)))  # straight to its left
    start = Pose(0.0, 0.0, 0.0)
    navigator.finished(start, start.moved(Twist(-0.003, 0.0, 0.0), 30.0), 30.0)
    head = navigator.next(start, lambda: AHEAD)
    assert head.kind == "head" and made == [0] and navigator.headings_left == 0
    assert head.genome == BACK  # its learner starts from the gait that walks best that way
    assert navigator.heading is not None
    assert navigator.heading.bearing == pytest.approx(math.pi / 2)
    # Mid-phase, its state goes through JSON: the resumed navigator proposes the same gait.
    navigator.finished(start, start.moved(Twist(0.0, 0.001, 0.0), 30.0), 30.0)
    second = navigator.next(start, lambda: AHEAD)
    restored = Navigator(settings, 4.0, 30.0, heading_learners=_learners(made))
    restored.restore(json.loads(json.dumps(navigator.state())), "checkpoint.navigation")
    assert restored.state() == navigator.state()
    assert restored.next(start, lambda: AHEAD).genome == second.genome
    # The phase's last window: its best gait (the one that walked left) is tried backwards,
    # then the robot walks what it has (the heading gaits are in the repertoire).
    navigator.finished(start, start.moved(Twist(0.0, 0.002, 0.0), 30.0), 30.0)
    assert navigator.heading is None
    tried = navigator.next(start, lambda: AHEAD)
    assert tried.kind == "try" and tried.genome == time_reversed(second.genome)
    origins = [g.origin for g in navigator.repertoire.gaits]
    assert origins == ["learned", "heading", "heading"]
    navigator.finished(start, start.moved(Twist(0.0, -0.002, 0.0), 30.0), 30.0)
    walk = navigator.next(start, lambda: AHEAD)
    assert walk.kind == "walk" and walk.gait == 2  # the one that walks left


def test_without_phases_left_or_a_gap_it_walks() -> None:
    settings = NavigationConfig(learn_windows=1, reversals=0, headings=0)
    navigator = Navigator(settings, 4.0, 30.0, heading_learners=_learners([]))
    navigator.first(BACK)
    navigator.see(ArenaView((0.0, 2.0), (3.0, 2.2)))
    start = Pose(0.0, 0.0, 0.0)
    navigator.finished(start, start.moved(Twist(-0.003, 0.0, 0.0), 30.0), 30.0)
    assert navigator.next(start, lambda: AHEAD).kind != "head"


def test_a_bad_heading_phase_names_its_place() -> None:
    navigator = Navigator(NavigationConfig(), 4.0, 30.0, heading_learners=_learners([]))
    state = navigator.state()
    state["heading"] = {"bearing": "left", "windows_left": 1, "number": 0, "learner": {}}
    with pytest.raises(ValueError, match=r"checkpoint.navigation.heading.bearing"):
        navigator.restore(state, "checkpoint.navigation")


def test_a_slow_turner_that_walks_away_meanwhile_does_not_close_the_gap() -> None:
    # Seed 3's spider in the twin: gaits walking right (-95 deg) or left (88 deg), the
    # fastest turning 0.11 deg/s while walking 2.1 mm/s; the LEDs at 159 deg.
    repertoire = Repertoire(10)
    repertoire.add(BACK, _polar(0.0021, -95.0, 0.11), 30.0)
    repertoire.add(AHEAD, _polar(0.00344, 88.0, 0.0), 30.0)
    pose = Pose(0.0, 0.0, 0.0)
    target = (2.4 * math.cos(math.radians(159.0)), 2.4 * math.sin(math.radians(159.0)))
    bearing = gap_bearing(repertoire, pose, *target, PlannerSettings())
    assert bearing == pytest.approx(math.radians(159.0))


def _polar(speed_m_s: float, direction_deg: float, turn_deg_s: float) -> Twist:
    direction = math.radians(direction_deg)
    return Twist(
        speed_m_s * math.cos(direction), speed_m_s * math.sin(direction), math.radians(turn_deg_s)
    )


def test_gaits_that_all_curve_left_cannot_hold_a_bearing_to_the_right() -> None:
    # Seed 3's gecko in the twin at 1.42 m from the LEDs, the LEDs 51 deg to its right: its
    # walking gaits all curve left (radii 0.17 m and 0.75 m), so walking the first 10 deg
    # off, or the second after a long way round, does not get it there.
    repertoire = Repertoire(10)
    repertoire.add(BACK, _polar(0.00222, -41.0, 0.76), 30.0)
    repertoire.add(AHEAD, _polar(0.00301, -2.0, 0.23), 30.0)
    pose, settings = Pose(0.0, 0.0, 0.0), PlannerSettings()
    target = (1.42 * math.cos(math.radians(-51.0)), 1.42 * math.sin(math.radians(-51.0)))
    assert gap_bearing(repertoire, pose, *target, settings) == pytest.approx(math.radians(-51.0))
    # A gait that turns right (the relearning phase found one) holds the bearing: no gap.
    repertoire.add(_spline_right(), _polar(0.0005, 0.0, -2.0), 30.0)
    assert gap_bearing(repertoire, pose, *target, settings) is None


def _spline_right() -> dict[str, Any]:
    return {"kind": "spline", "period_s": 4.0, "points": [[0.5, 0.5, 0.5], [0.1, 0.9, 0.1]]}
