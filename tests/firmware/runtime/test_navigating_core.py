"""RobotCore with [navigation] repertoire: learning windows, then the planner's walks."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from firmware.brains.base import SensorReadings
from firmware.config import ConfigError, NavigationConfig, RobotConfig, config_for_body
from firmware.navigation.arena_view import ArenaView
from firmware.navigation.pose import Pose, Twist
from firmware.runtime.checkpoint import load_checkpoint, save_checkpoint
from firmware.runtime.core import Evaluation, RobotCore
from firmware.runtime.learners import heading_learner, make_learner
from firmware.tracking import WindowMeasurement
from tests.firmware.zoo_bodies import spider

TARGET = (2.84, 2.06)


def _config(tmp_path: Path) -> RobotConfig:
    config = config_for_body(spider(), "spider9", 7, evaluation_time_s=8.0)
    paths = type(config.paths)(tmp_path / "cp.json", tmp_path / "log", tmp_path / "hb")
    navigation = NavigationConfig(mode="repertoire", learn_windows=3)
    return config.replace(paths=paths, navigation=navigation)


class Floor:
    """A fake arena: the k-th proposal the robot plays walks straight along a body angle."""

    def __init__(self) -> None:
        self.pose = Pose(0.5, 0.5, 0.0)
        self.directions: dict[str, float] = {}

    def twist(self, genome: dict[str, object]) -> Twist:
        key = json.dumps(genome, sort_keys=True)
        angle = self.directions.setdefault(key, math.radians(40.0 * len(self.directions)))
        return Twist(0.004 * math.cos(angle), 0.004 * math.sin(angle), math.radians(0.05))

    def window(self, genome: dict[str, object], seconds: float) -> WindowMeasurement:
        start, self.pose = self.pose, self.pose.moved(self.twist(genome), seconds)
        moved = math.dist((start.x, start.y), (self.pose.x, self.pose.y))
        return WindowMeasurement(moved, moved, seconds, None, start, self.pose)


def _run(
    core: RobotCore, floor: Floor, windows: int, t: float = 0.0
) -> tuple[list[Evaluation], float]:
    evaluations: list[Evaluation] = []
    playing = core.navigator.playing if core.navigator else None
    while len(evaluations) < windows:
        out = core.tick(t, SensorReadings(light=0.5))
        t = round(t + 0.02, 10)
        if out.window_end is not None:
            assert playing is not None
            seconds = out.window_end.ended_s - out.window_end.started_s
            measured = floor.window(playing.genome, seconds)
            core.navigator.see(ArenaView(TARGET, (3.0, 2.2)))  # type: ignore[union-attr]
            evaluations.append(core.complete(out.window_end.index, measured, None))
            playing = core.navigator.playing  # type: ignore[union-attr]
    return evaluations, t


def test_a_navigating_robot_learns_first_then_walks_towards_the_target(tmp_path: Path) -> None:
    config = _config(tmp_path)
    learner = make_learner(config)
    core = RobotCore(config, learner)
    floor = Floor()
    evaluations, _ = _run(core, floor, 14)
    kinds = [e.kind for e in evaluations]
    # Three learning windows, three gaits tried backwards (at most four: there are three),
    # then the planner's walks.
    assert kinds[:6] == ["learn"] * 3 + ["try"] * 3 and set(kinds[6:]) == {"walk"}
    assert learner is not None and learner.state()["evaluations"] == 3  # walks are not learned
    start = math.dist((0.5, 0.5), TARGET)
    assert math.dist((floor.pose.x, floor.pose.y), TARGET) < start - 0.1
    assert all(e.gait is not None for e in evaluations[6:])


def test_a_restarted_robot_resumes_its_repertoire_and_window(tmp_path: Path) -> None:
    config = _config(tmp_path)
    core = RobotCore(config, make_learner(config))
    floor = Floor()
    evaluations, _ = _run(core, floor, 5)
    save_checkpoint(config.paths.checkpoint, evaluations[-1].checkpoint)
    resumed = load_checkpoint(config.paths.checkpoint, config.name, config.hinge_count)
    assert resumed is not None and resumed.navigation is not None
    again = RobotCore(config, make_learner(config, resumed.learner), resumed)
    assert again.navigator is not None and core.navigator is not None
    assert again.navigator.state() == core.navigator.state()
    assert again.brain.step(0.0, 0.02, SensorReadings()).tolist() == pytest.approx(
        core.brain.step(0.0, 0.02, SensorReadings()).tolist()
    )


def test_a_corrupt_navigation_state_is_refused_naming_the_checkpoint(tmp_path: Path) -> None:
    config = _config(tmp_path)
    core = RobotCore(config, make_learner(config))
    evaluations, _ = _run(core, Floor(), 2)
    checkpoint = evaluations[-1].checkpoint
    assert checkpoint.navigation is not None
    broken = {**checkpoint.navigation, "learn_left": -1}
    save_checkpoint(config.paths.checkpoint, replace(checkpoint, navigation=broken))
    resumed = load_checkpoint(config.paths.checkpoint, config.name, config.hinge_count)
    with pytest.raises(ConfigError, match=r"cp\.json: checkpoint\.navigation\.learn_left"):
        RobotCore(config, make_learner(config, resumed.learner if resumed else None), resumed)


def test_a_heading_phase_has_its_own_seeded_learner_and_resumes_from_the_checkpoint(
    tmp_path: Path,
) -> None:
    config = _config(tmp_path)
    first, again = heading_learner(config, 0, None), heading_learner(config, 0, None)
    assert first.ask() == again.ask()  # a seed of its own, the same every time
    assert first.ask() != heading_learner(config, 1, None).ask()
    walking = make_learner(config)
    assert walking is not None and first.ask() != walking.ask()  # not the walking learner's
    first.tell(1.0)
    resumed = heading_learner(config, 0, json.loads(json.dumps(first.state())))
    assert resumed.ask() == first.ask()
    broken = {**first.state(), "config": {**first.state()["config"], "ranking_size": 3}}
    with pytest.raises(ConfigError, match=r"checkpoint\.navigation\.heading\.learner"):
        heading_learner(config, 0, broken)


def test_a_new_heading_learner_starts_from_the_gait_it_is_given(tmp_path: Path) -> None:
    config = _config(tmp_path)
    gait = make_learner(config)
    assert gait is not None
    start = gait.ask()
    assert heading_learner(config, 0, None, start).ask() == start
