"""Navigation towards the mating area: twists, the planner, the detour, the navigator's state."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from firmware.brains.spline import SplinePolicy, time_reversed
from firmware.config import NavigationConfig
from firmware.navigation.arena_view import ArenaView
from firmware.navigation.detour import aim
from firmware.navigation.navigator import Navigator
from firmware.navigation.planner import PlannerSettings, plan, time_to_go
from firmware.navigation.pose import Pose, Twist
from firmware.navigation.repertoire import Repertoire

WALK = {"kind": "spline", "name": "walk"}
SPIN = {"kind": "spline", "name": "spin"}


@pytest.mark.parametrize(
    "twist",
    [Twist(0.004, 0.0, 0.0), Twist(-0.002, 0.003, math.radians(0.5)), Twist(0.0, 0.0, -0.02)],
)
def test_a_twist_measured_between_two_poses_replays_to_the_same_end(twist: Twist) -> None:
    start = Pose(1.0, 0.5, 2.0)
    end = start.moved(twist, 30.0)
    measured = Twist.between(start, end, 30.0)
    assert measured.to_json() == pytest.approx(twist.to_json(), abs=1e-12)
    again = start.moved(measured, 30.0)
    assert (again.x, again.y, again.heading) == pytest.approx((end.x, end.y, end.heading))


def test_an_arc_turns_the_heading_and_curves_the_path() -> None:
    # 1 cm/s forward while turning 90 degrees in 10 s: a quarter circle of radius 0.1/(pi/2).
    end = Pose(0.0, 0.0, 0.0).moved(Twist(0.01, 0.0, math.pi / 20), 10.0)
    radius = 0.1 / (math.pi / 2)
    assert (end.x, end.y) == pytest.approx((radius, radius))
    assert end.heading == pytest.approx(math.pi / 2)


def _repertoire() -> Repertoire:
    repertoire = Repertoire(10)
    repertoire.add(WALK, Twist(0.004, 0.0, 0.0), 30.0)  # walks forward, straight
    repertoire.add(SPIN, Twist(0.0, 0.0, math.radians(1.0)), 30.0)  # turns left on the spot
    return repertoire


def test_facing_the_target_the_planner_walks_a_whole_window() -> None:
    move = plan(_repertoire(), Pose(0.0, 0.0, 0.0), 2.0, 0.0, 4.0, 30.0)
    assert move is not None and move.gait == 0 and move.seconds == 30.0
    assert move.expected.x == pytest.approx(0.12)


def test_facing_away_it_turns_first_and_only_as_long_as_needed() -> None:
    # The target is 90 degrees to the left: a quarter turn at 1 deg/s is 90 s, so the first
    # move turns for a whole window; closer to the heading it turns only as long as needed.
    repertoire = _repertoire()
    pose = Pose(0.0, 0.0, -math.pi / 2)
    move = plan(repertoire, pose, 0.0, 2.0, 4.0, 30.0)
    assert move is not None and move.gait == 1 and move.seconds == 30.0
    # 20 degrees left to go: it turns 16 (4 cycles), walking 4 degrees off is sooner than more
    pose = Pose(0.0, 0.0, math.radians(70.0))
    move = plan(repertoire, pose, 0.0, 2.0, 4.0, 30.0)
    assert move is not None and move.gait == 1 and move.seconds == 16.0
    pose = Pose(0.0, 0.0, math.radians(85.0))  # 5 degrees off: walking at an angle is sooner
    move = plan(repertoire, pose, 0.0, 2.0, 4.0, 30.0)
    assert move is not None and move.gait == 0 and move.seconds == 30.0


def test_with_only_a_right_turn_the_left_target_is_reached_the_long_way() -> None:
    repertoire = Repertoire(10)
    repertoire.add(WALK, Twist(0.004, 0.0, 0.0), 30.0)
    repertoire.add(SPIN, Twist(0.0, 0.0, -math.radians(1.0)), 30.0)
    left = time_to_go(repertoire, Pose(0.0, 0.0, 0.0), 0.0, 1.0, PlannerSettings())
    assert left == pytest.approx(270.0 + 1.0 / 0.004)


def test_no_walking_gait_means_no_plan() -> None:
    repertoire = Repertoire(10)
    repertoire.add(SPIN, Twist(0.0, 0.0, 0.01), 30.0)
    assert plan(repertoire, Pose(0.0, 0.0, 0.0), 1.0, 0.0, 4.0, 30.0) is None


def test_a_robot_in_the_way_is_passed_on_the_shorter_side_inside_the_floor() -> None:
    start, target = (0.5, 0.5), (2.5, 0.5)
    assert aim(start, target, [(1.5, 1.5)], 0.4) == target  # not in the way
    assert aim(start, target, [(0.2, 0.5)], 0.4) == target  # behind
    waypoint = aim(start, target, [(1.5, 0.55)], 0.4)
    assert waypoint == pytest.approx((1.5, 0.55 - 0.6))  # the shorter side: below it
    inside = aim(start, target, [(1.5, 0.55)], 0.4, floor=(3.0, 2.2))
    assert inside == pytest.approx((1.5, 0.55 + 0.6))  # below is off the floor


def test_replaying_a_gait_refines_its_twist_and_a_full_repertoire_drops_the_least_useful() -> None:
    repertoire = Repertoire(3)
    repertoire.add(WALK, Twist(0.004, 0.0, 0.0), 30.0)
    repertoire.update(0, Twist(0.002, 0.0, 0.0), 30.0)
    assert repertoire.gaits[0].twist.forward_m_s == pytest.approx(0.003)  # the mean of two
    repertoire.add({"kind": "spline", "name": "slow"}, Twist(0.0001, 0.0, 0.0), 30.0)
    repertoire.add(SPIN, Twist(0.0, 0.0, 0.01), 30.0)
    repertoire.add({"kind": "spline", "name": "fast"}, Twist(0.006, 0.0, 0.0), 30.0)
    names = [g.genome["name"] for g in repertoire.gaits]
    assert names == ["walk", "spin", "fast"]


def test_the_navigator_learns_then_walks_and_relearns_when_stuck() -> None:
    settings = NavigationConfig(learn_windows=2, relearn_windows=1, stall_s=60.0, reversals=0)
    navigator = Navigator(settings, 4.0, 30.0)
    proposals = iter([WALK, SPIN, {"kind": "spline", "name": "third"}])
    playing = navigator.first(next(proposals))
    assert playing.kind == "learn"
    navigator.see(ArenaView((2.0, 0.0), (3.0, 2.2)))
    start = Pose(0.0, 0.0, 0.0)
    navigator.finished(start, start.moved(Twist(0.004, 0.0, 0.0), 30.0), 30.0)
    assert navigator.next(start, lambda: next(proposals)).kind == "learn"
    navigator.finished(start, start.moved(Twist(0.0, 0.0, 0.01), 30.0), 30.0)
    walk = navigator.next(start, lambda: next(proposals))
    assert walk.kind == "walk" and walk.gait == 0 and walk.genome == WALK
    # It walks but does not get closer (a wall): after stall_s it learns again.
    for _ in range(3):
        navigator.finished(start, start, walk.seconds)
        if navigator.learn_left:
            break
        walk = navigator.next(start, lambda: next(proposals))
    assert navigator.stalls == 1 and navigator.next(start, lambda: next(proposals)).kind == "learn"
    # Its state goes through JSON and back unchanged.
    restored = Navigator(settings, 4.0, 30.0)
    restored.restore(json.loads(json.dumps(navigator.state())), "checkpoint.navigation")
    assert restored.state() == navigator.state()


def test_a_bad_navigation_state_names_its_place() -> None:
    navigator = Navigator(NavigationConfig(), 4.0, 30.0)
    state = navigator.state()
    state["repertoire"] = [{"genome": {}, "twist": [0.0, "x", 0.0], "plays": 1, "seconds": 30}]
    with pytest.raises(ValueError, match=r"checkpoint.navigation.repertoire\[0\].twist"):
        navigator.restore(state, "checkpoint.navigation")


def test_a_spline_played_backwards_is_the_same_curve_in_reverse_time() -> None:
    points = [[0.1, 0.9, 0.4, 0.6], [0.5, 0.2, 0.8, 0.3]]
    genome = {"kind": "spline", "period_s": 4.0, "points": points}
    forwards = SplinePolicy.from_json(genome)
    backwards = SplinePolicy.from_json(time_reversed(genome))
    phases = np.array([0.0, 0.1, 0.33, 0.5, 0.77])
    assert backwards.values(phases) == pytest.approx(forwards.values(1.0 - phases), abs=1e-12)
    assert time_reversed(time_reversed(genome)) == genome


def test_after_learning_the_fastest_and_most_turning_gaits_are_tried_backwards() -> None:
    settings = NavigationConfig(learn_windows=3, reversals=2)
    navigator = Navigator(settings, 4.0, 30.0)
    learned = [_spline(k) for k in range(4)]
    twists = [Twist(0.001, 0.0, 0.0), Twist(0.004, 0.0, 0.0), Twist(0.0, 0.0, -0.01)]
    navigator.first(learned[0])
    start = Pose(0.0, 0.0, 0.0)
    for k, twist in enumerate(twists):
        navigator.finished(start, start.moved(twist, 30.0), 30.0)
        navigator.next(start, lambda k=k: learned[k + 1])  # type: ignore[misc]
    # The fastest walker (1) and the fastest turner (2), each played backwards.
    assert navigator.playing is not None and navigator.playing.kind == "try"
    assert navigator.playing.genome == time_reversed(learned[1])
    navigator.finished(start, start.moved(Twist(-0.004, 0.0, 0.0), 30.0), 30.0)
    assert navigator.next(start, lambda: learned[3]).genome == time_reversed(learned[2])
    navigator.finished(start, start.moved(Twist(0.0, 0.0, 0.01), 30.0), 30.0)
    origins = [(g.origin, g.reversal_tried) for g in navigator.repertoire.gaits]
    assert (
        origins
        == [("learned", False), ("learned", True), ("learned", True)] + [("reversed", False)] * 2
    )
    assert navigator.trials == []


def _spline(k: int) -> dict[str, object]:
    return {"kind": "spline", "period_s": 4.0, "points": [[0.1 * k, 0.5, 0.9 - 0.1 * k]]}


def test_learning_goes_on_until_a_gait_walks() -> None:
    navigator = Navigator(NavigationConfig(learn_windows=1, reversals=0, walk_m_s=0.001), 4.0, 30.0)
    navigator.first(_spline(0))
    navigator.see(ArenaView((2.0, 0.0)))
    start = Pose(0.0, 0.0, 0.0)
    navigator.finished(start, start.moved(Twist(0.0005, 0.0, 0.01), 30.0), 30.0)
    assert navigator.next(start, lambda: _spline(1)).kind == "learn"  # 0.5 mm/s: not yet
    navigator.finished(start, start.moved(Twist(0.002, 0.0, 0.0), 30.0), 30.0)
    assert navigator.next(start, lambda: _spline(2)).kind == "walk"


def test_standing_still_is_not_a_move_while_some_move_gets_on() -> None:
    repertoire = _repertoire()
    repertoire.add({"kind": "spline", "name": "still"}, Twist(0.0, 0.0, 0.0), 30.0)
    for heading in (-math.pi / 2, 0.0, math.pi / 3, math.pi):
        pose = Pose(0.0, 0.0, heading)
        move = plan(repertoire, pose, 0.0, 2.0, 4.0, 30.0)
        assert move is not None and move.gait != 2
        now = time_to_go(repertoire, pose, 0.0, 2.0, PlannerSettings())
        assert move.time_to_go_s <= now - 0.25 * move.seconds


def test_a_gait_that_walks_while_it_turns_is_charged_for_the_walk_back() -> None:
    repertoire = Repertoire(10)
    repertoire.add(WALK, Twist(0.004, 0.0, 0.0), 30.0)
    repertoire.add(SPIN, Twist(0.002, 0.0, math.radians(1.0)), 30.0)  # turns walking 2 mm/s
    left = time_to_go(repertoire, Pose(0.0, 0.0, 0.0), 0.0, 1.0, PlannerSettings())
    # 90 s of turning, 0.18 m walked meanwhile (45 s back at 4 mm/s), then 250 s there; the
    # turner itself pointed at the target after a 90 deg turn is slower: 135 + 500 s.
    assert left == pytest.approx(90.0 * (1.0 + 0.002 / 0.004) + 1.0 / 0.004)
