"""The robot loop: the tick sequence the Pi and the twin share, over fake ports."""

from __future__ import annotations

import dataclasses
import itertools

from firmware.brains.base import SensorReadings
from firmware.config import config_for_body
from firmware.runtime.core import Evaluation, RobotCore, TickOutput, WindowEnd
from firmware.runtime.learners import make_learner
from firmware.runtime.loop import Measured, RobotLoop
from firmware.tracking import WindowMeasurement
from genome.formats import read_genome


class Recorder:
    """Tracking, mating and events at once; every call is written down in order."""

    def __init__(self, answer_now: bool) -> None:
        self.answer_now = answer_now
        self.calls: list[tuple[str, object]] = []
        self.pending: list[Measured] = []
        self.later: list[Measured] = []

    def start(self, index: int, t: float) -> None:
        self.calls.append(("start", index))

    def end(self, window: WindowEnd, t: float) -> None:
        self.calls.append(("end", window.index))
        measured = Measured(window, WindowMeasurement(0.1, 0.2, 1.0))
        (self.pending if self.answer_now else self.later).append(measured)

    def ready(self) -> list[Measured]:
        ready, self.pending = self.pending, []
        return ready

    def step(self, core: RobotCore, t: float) -> None:
        self.calls.append(("mating", core.life.state.value))

    def ticked(self, out: TickOutput, t: float) -> None:
        self.calls.append(("ticked", out.window_started))

    def evaluated(self, measured: Measured, evaluation: Evaluation, core: RobotCore) -> None:
        self.calls.append(("evaluated", evaluation.index))

    def window_started(self, index: int, t: float) -> None:
        self.calls.append(("window_started", index))

    def window_abandoned(self, index: int, t: float) -> None:
        self.calls.append(("window_abandoned", index))

    def window_ended(self, window: WindowEnd, t: float) -> None:
        self.calls.append(("window_ended", window.index))

    def life_state(self, state: str, t: float) -> None:
        self.calls.append(("life_state", state))


def _loop(answer_now: bool) -> tuple[RobotLoop, Recorder, float]:
    config = config_for_body(read_genome("spider9").body, "spider9", 3)
    config = dataclasses.replace(config, evaluation_time_s=0.1)
    core = RobotCore(config, make_learner(config))
    ports = Recorder(answer_now)
    return RobotLoop(core, ports, ports, ports), ports, 1.0 / config.tick_rate_hz


def _run(loop: RobotLoop, dt: float, ticks: int) -> None:
    for k in range(1, ticks + 1):
        loop.step(k * dt, SensorReadings(light=0.2))


def test_one_tick_in_order_and_a_ready_measurement_completed_in_it() -> None:
    loop, ports, dt = _loop(answer_now=True)
    _run(loop, dt, 7)
    assert ports.calls[:5] == [
        ("ticked", 0),
        ("start", 0),
        ("window_started", 0),
        ("mating", "evaluating"),
        ("life_state", "evaluating"),
    ]
    end = ports.calls.index(("end", 0))
    assert ports.calls[end : end + 3] == [("end", 0), ("window_ended", 0), ("evaluated", 0)]
    assert loop.core.evaluations == 1
    states = [value for kind, value in ports.calls if kind == "life_state"]
    assert all(a != b for a, b in itertools.pairwise(states))  # told only on a change


def test_a_measurement_that_comes_later_is_completed_at_the_next_tick() -> None:
    loop, ports, dt = _loop(answer_now=False)
    _run(loop, dt, 7)
    assert ("evaluated", 0) not in ports.calls and loop.core.evaluations == 0
    ports.pending, ports.later = ports.later, []  # the worker's answer arrives
    calls = len(ports.calls)
    loop.step(8 * dt, SensorReadings(light=0.2))
    assert ports.calls[calls] == ("evaluated", 0)  # first thing of the tick, before it ticks
    assert loop.core.evaluations == 1
