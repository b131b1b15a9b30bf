"""The robot's tick-driven core: time and sensor readings in, hinge targets and LED out."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from firmware.brains.base import Brain, SensorReadings
from firmware.config import ConfigError, RobotConfig
from firmware.hal.status_led import LifeLed
from firmware.learning.base import Learner
from firmware.learning.fitness import FitnessWeights, light_gain, rlpower_reward
from firmware.life import LifeMachine, LifeSettings, LifeState
from firmware.navigation.navigator import Navigator, WindowKind
from firmware.runtime.checkpoint import Checkpoint
from firmware.runtime.learners import heading_learner, initial_genome, make_brain
from firmware.tracking import WindowMeasurement, implausibility

# A window whose tracked duration is shorter than this fraction of the evaluation time was
# not (all) ours: the tracker restarted, lost the marker, or missed the start request.
MIN_TRACKED_FRACTION = 0.5

_LED_OF_STATE = {state: state.led for state in LifeState}  # looked up once, not per tick


@dataclass(frozen=True, slots=True)
class WindowEnd:
    """An evaluation window is over: fetch its measurement and call `complete(index, ...)`."""

    index: int
    started_s: float
    ended_s: float
    light_mean: float | None
    light_gain: float | None = None  # second half's mean light minus the first's (>= 0)


@dataclass(frozen=True, slots=True)
class TickOutput:
    """What one tick produces: hinge targets (rad), the LED colour and window events."""

    targets_rad: NDArray[np.float64]
    led: LifeLed
    window_started: int | None = None  # evaluation index whose window starts at this tick
    window_end: WindowEnd | None = None
    window_abandoned: int | None = None  # evaluation index whose window a mate wait cut off


@dataclass(frozen=True)
class Evaluation:
    """The outcome of one window, and the checkpoint to save now."""

    index: int
    fitness: float | None
    reason: str  # "ok", or why there is no fitness
    checkpoint: Checkpoint
    kind: WindowKind = "learn"  # a learner's window, or a navigator's try or walk (not learned)
    gait: int | None = None  # a walk's gait in the navigator's repertoire


class RobotCore:
    """Brain, learner and evaluation windows of one robot (deterministic given its inputs)."""

    def __init__(
        self,
        config: RobotConfig,
        learner: Learner | None,
        resumed: Checkpoint | None = None,
    ) -> None:
        self.config = config
        self.learner = learner
        fit = config.fitness
        self.weights = FitnessWeights(
            fit.path, fit.displacement, fit.light, fit.light_term, fit.towards_light
        )
        self.evaluations = 0 if resumed is None else resumed.evaluations
        self.invalid_evaluations = 0 if resumed is None else resumed.invalid_evaluations
        self.best_fitness = None if resumed is None else resumed.best_fitness
        self.navigator = navigator_of(config, learner, resumed)
        first = initial_genome(config, learner)
        if self.navigator is not None:
            first = self.navigator.first(first).genome
        self.brain: Brain = make_brain(config, first)
        self._last_t: float | None = None
        self._window_start: float | None = None
        self._start_pending = learner is not None
        self._awaiting: int | None = None
        self._light_sums = [0.0, 0.0]  # first and second half of the window
        self._light_counts = [0, 0]
        self._ended_gain: float | None = None
        self._held: NDArray[np.float64] | None = None
        self.life = LifeMachine(LifeSettings.from_config(config))
        self._first_dt = 1.0 / config.tick_rate_hz
        self._window_s = config.evaluation_time_s
        if self.navigator is not None and self.navigator.playing is not None:
            self._window_s = self.navigator.playing.seconds
        self._half_window_s = 0.5 * self._window_s

    @property
    def awaiting(self) -> int | None:
        """The evaluation index whose measurement is awaited (None while a window runs)."""
        return self._awaiting

    def tick(self, t: float, sensors: SensorReadings) -> TickOutput:
        """Advance to time t (s): the brain's hinge targets and what to show and do."""
        last_t = self._last_t
        dt = self._first_dt if last_t is None else t - last_t
        if dt <= 0.0:
            raise ValueError(f"RobotCore.tick: time went from {last_t} to {t}")
        self._last_t = t
        life = self.life
        if self._held is not None and life.waiting:
            return self._hold(t, sensors)
        started = None
        if self._start_pending:
            self._start_pending = False
            self._window_start = t
            self._light_sums, self._light_counts = [0.0, 0.0], [0, 0]
            started = self.evaluations
        targets = self._held = self.brain.step(t, dt, sensors)
        ended = None
        light = sensors.light
        window_start = self._window_start
        evaluating = window_start is not None and self._awaiting is None
        if evaluating:
            assert window_start is not None
            since = t - window_start
            if light is not None:
                half = 0 if since < self._half_window_s else 1
                self._light_sums[half] += light
                self._light_counts[half] += 1
            if since >= self._window_s - 1e-9:
                ended = self._end_window(t)
                evaluating = False  # the window is over: awaiting its measurement
        state = life.tick(t, light, evaluating, self.best_fitness)
        return TickOutput(targets, _LED_OF_STATE[state], started, ended)

    def _end_window(self, t: float) -> WindowEnd:
        assert self._window_start is not None
        sums, counts = self._light_sums, self._light_counts
        light = sum(sums) / sum(counts) if sum(counts) else None
        gain = None
        if counts[0] and counts[1]:
            clip = [min(max(sums[i] / counts[i], 0.0), 1.0) for i in (0, 1)]
            gain = light_gain(clip[0], clip[1])
        self._ended_gain = gain
        self._awaiting = self.evaluations
        return WindowEnd(self.evaluations, self._window_start, t, light, gain)

    def _hold(self, t: float, sensors: SensorReadings) -> TickOutput:
        """Waiting for a mate: the last targets again, no window (one under way is dropped)."""
        assert self._held is not None
        abandoned = None
        if self._window_start is not None and self._awaiting is None:
            abandoned = self.evaluations
            self._window_start = None
            self._start_pending = self.learner is not None
            self.brain.reset()
        return TickOutput(self._held, self._led(t, sensors), window_abandoned=abandoned)

    def _led(self, t: float, sensors: SensorReadings) -> LifeLed:
        evaluating = self._window_start is not None and self._awaiting is None
        return _LED_OF_STATE[self.life.tick(t, sensors.light, evaluating, self.best_fitness)]

    def fitness_of(
        self,
        measurement: WindowMeasurement | None,
        light_mean: float | None,
        gain: float | None = None,
    ) -> tuple[float | None, str]:
        """The window's fitness (weighted mix with the configured light term), or None and the
        reason it is invalid."""
        if measurement is None:
            return None, "no measurement from the tracking server"
        wanted = MIN_TRACKED_FRACTION * self._window_s
        if measurement.duration_s < wanted:
            return None, f"tracked for {measurement.duration_s:.2f} s only (< {wanted:.2f} s)"
        problem = implausibility(measurement)
        if problem is not None:
            return None, problem
        term = gain if self.weights.light_term == "gain" else light_mean
        light = min(max(term or 0.0, 0.0), 1.0)
        towards = measurement.towards_light_m
        if self.config.fitness.form == "speed6":
            fitness = rlpower_reward(measurement.displacement_m, 0.0, measurement.duration_s)
        elif self.weights.towards_light > 0.0 and towards is None:
            return None, "the tracking server gave no progress towards the light"
        else:
            fitness = self.weights.score(
                measurement.path_m, measurement.displacement_m, light, towards or 0.0
            )
        if not math.isfinite(fitness):
            return None, f"fitness {fitness} is not a number the learner can rank"
        return fitness, "ok"

    def complete(
        self, index: int, measurement: WindowMeasurement | None, light_mean: float | None
    ) -> Evaluation:
        """Score the window; a learning window's fitness goes to the learner, a walk's motion
        to the navigator; switch to the next window's policy. The checkpoint to save."""
        if self.learner is None or self._awaiting != index:
            raise ValueError(f"RobotCore.complete: evaluation {index} is not awaited")
        fitness, reason = self.fitness_of(measurement, light_mean, self._ended_gain)
        navigator = self.navigator
        kind: WindowKind = "learn"
        gait = None
        if navigator is not None and navigator.playing is not None:
            kind, gait = navigator.playing.kind, navigator.playing.gait
        if kind == "learn":
            self.learner.tell(fitness)
        self.evaluations += 1
        if fitness is None:
            self.invalid_evaluations += 1
        elif self.best_fitness is None or fitness > self.best_fitness:
            self.best_fitness = fitness
        if navigator is None:
            genome = self.learner.ask()
        else:
            end = None if measurement is None else measurement.end_pose
            if measurement is not None and fitness is not None:  # else it says nothing
                navigator.finished(measurement.start_pose, end, self._window_s)
            playing = navigator.next(end, self.learner.ask)
            genome, self._window_s = playing.genome, playing.seconds
            self._half_window_s = 0.5 * self._window_s
        self.brain = make_brain(self.config, genome)
        self.brain.reset()
        self._awaiting = None
        self._start_pending = True
        return Evaluation(index, fitness, reason, self.checkpoint(), kind, gait)

    def checkpoint(self) -> Checkpoint:
        """The state to save now."""
        return Checkpoint(
            robot=self.config.name,
            hinge_count=self.config.hinge_count,
            evaluations=self.evaluations,
            invalid_evaluations=self.invalid_evaluations,
            best_fitness=self.best_fitness,
            learner=None if self.learner is None else self.learner.state(),
            navigation=None if self.navigator is None else self.navigator.state(),
        )


def navigator_of(
    config: RobotConfig, learner: Learner | None, resumed: Checkpoint | None
) -> Navigator | None:
    """The config's navigator (resumed from the checkpoint), or None: no navigation, or no
    learner to make gaits with."""
    if config.navigation.mode == "off" or learner is None:
        return None
    navigator = Navigator(
        config.navigation,
        config.brain.gait_period_s,
        config.evaluation_time_s,
        heading_learners=lambda number, state, initial: heading_learner(
            config, number, state, initial
        ),
    )
    if resumed is not None and resumed.navigation is not None:
        try:
            navigator.restore(resumed.navigation, "checkpoint.navigation")
        except ValueError as error:
            raise ConfigError(f"{config.paths.checkpoint}: {error}") from None
    return navigator
