"""Tick core determinism and windows, drift-free runner, checkpoints, watchdog decisions."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest

from firmware.brains.base import SensorReadings
from firmware.config import ConfigError, RobotConfig, config_for_body
from firmware.hal.mock.clock import ManualClock
from firmware.learning.rlpower import RLPower
from firmware.runtime.checkpoint import load_checkpoint, save_checkpoint
from firmware.runtime.core import RobotCore
from firmware.runtime.heartbeat import HeartbeatWriter
from firmware.runtime.learners import make_learner
from firmware.runtime.runner import RealTimeRunner
from firmware.runtime.watchdog import Watchdog
from firmware.tracking import WindowMeasurement
from tests.firmware.zoo_bodies import spider


def _config(tmp_path: Path) -> RobotConfig:
    config = config_for_body(spider(), "spider9", 7, evaluation_time_s=1.0)
    paths = type(config.paths)(tmp_path / "cp.json", tmp_path / "log", tmp_path / "hb")
    return config.replace(paths=paths)


def _drive(config: RobotConfig, ticks: int) -> tuple[list[np.ndarray], RobotCore]:
    core = RobotCore(config, make_learner(config))
    outputs = []
    for k in range(ticks):
        out = core.tick(k * 0.02, SensorReadings(light=0.4))
        outputs.append(out.targets_rad)
        if out.window_end is not None:
            measured = WindowMeasurement(0.1, 0.2, 1.0)
            core.complete(out.window_end.index, measured, out.window_end.light_mean)
    return outputs, core


def test_core_is_deterministic_and_learns_once_per_window(tmp_path: Path) -> None:
    config = _config(tmp_path)
    first, core = _drive(config, 260)
    second, _ = _drive(config, 260)
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=True))
    assert core.evaluations == 5  # windows of 1 s (51 ticks with the start tick) in 5.2 s
    assert core.best_fitness == pytest.approx(1 * 0.2 + 5 * 0.1 + 2 * 0.4)
    assert all(np.all(np.abs(t) <= np.radians(45) + 1e-12) for t in first)


def test_windows_start_and_end_on_the_time_grid(tmp_path: Path) -> None:
    core = RobotCore(_config(tmp_path), make_learner(_config(tmp_path)))
    out = core.tick(0.0, SensorReadings())
    assert out.window_started == 0 and out.window_end is None
    ends = [k for k in range(1, 60) if core.tick(k * 0.02, SensorReadings()).window_end]
    assert ends == [50]
    evaluation = core.complete(0, None, None)
    assert evaluation.fitness is None and evaluation.checkpoint.invalid_evaluations == 1
    assert core.tick(60 * 0.02, SensorReadings()).window_started == 1
    with pytest.raises(ValueError, match="not awaited"):
        core.complete(0, None, None)


def test_short_tracking_is_invalid(tmp_path: Path) -> None:
    core = RobotCore(_config(tmp_path), make_learner(_config(tmp_path)))
    fitness, reason = core.fitness_of(WindowMeasurement(1.0, 1.0, 0.2), 0.5)
    assert fitness is None and "tracked for 0.20 s" in reason


def test_checkpoint_resume_continues_the_same_learner(tmp_path: Path) -> None:
    config = _config(tmp_path)
    _, core = _drive(config, 160)
    save_checkpoint(config.paths.checkpoint, core.checkpoint())
    loaded = load_checkpoint(config.paths.checkpoint, "spider9", config.hinge_count)
    assert loaded == core.checkpoint()
    assert loaded is not None and loaded.learner is not None
    resumed = make_learner(config, loaded.learner)
    assert resumed is not None and resumed.ask() == core.learner.ask()  # type: ignore[union-attr]
    assert not list(tmp_path.glob(".cp.json.*"))  # no temp files left behind
    with pytest.raises(ConfigError, match="checkpoint of 'spider9'"):
        load_checkpoint(config.paths.checkpoint, "gecko7", 6)
    config.paths.checkpoint.write_text("{bad")
    with pytest.raises(ConfigError, match="bad JSON"):
        load_checkpoint(config.paths.checkpoint, "spider9", 8)


def test_runner_keeps_absolute_deadlines_and_counts_overruns() -> None:
    clock = ManualClock()
    runner = RealTimeRunner(0.02, clock=clock, sleep=clock.sleep, spin_s=0.0)
    seen: list[float] = []

    def step(t: float, late: float) -> None:
        seen.append(t)
        clock.advance(0.005 if len(seen) != 3 else 0.05)  # the third tick overruns

    stats = runner.run(step, duration_s=0.2)
    assert seen[:3] == [0.0, 0.02, 0.04]
    assert seen[3] == pytest.approx(0.1)  # ticks 3 and 4 are skipped, not bunched
    assert stats.overruns == 1 and stats.skipped == 2
    assert stats.ticks == len(seen) and stats.max_s == pytest.approx(0.0)


def test_watchdog_relaxes_on_stall_and_rearms(tmp_path: Path) -> None:
    config = _config(tmp_path)
    clock = ManualClock()
    relaxed: list[float] = []

    def relax() -> str:
        relaxed.append(clock())
        return "test"

    watchdog = Watchdog(config, logging.getLogger("test"), relax=relax, clock=clock)
    heart = HeartbeatWriter(config.paths.heartbeat)
    watchdog.poll()
    assert not watchdog.armed  # nothing ticks yet
    heart.beat()
    watchdog.poll()
    assert watchdog.armed
    clock.advance(0.15)
    watchdog.poll()
    assert relaxed == []
    clock.advance(0.1)
    watchdog.poll()
    assert relaxed == [pytest.approx(0.25)]
    heart.beat()
    watchdog.poll()
    assert watchdog.armed and not watchdog.relaxed
    heart.stopped()
    clock.advance(1.0)
    watchdog.poll()
    assert len(relaxed) == 1 and not watchdog.armed
    heart.close()


def test_learner_resume_is_exactly_rlpower_from_state(tmp_path: Path) -> None:
    config = _config(tmp_path)
    _, core = _drive(config, 110)
    state = core.checkpoint().learner
    assert isinstance(core.learner, RLPower)
    restored = RLPower.from_state(state)
    assert restored.state() == state
