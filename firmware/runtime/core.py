"""The robot's tick-driven core: time and sensor readings in, hinge targets and LED colour out.

No wall clock and no I/O inside: the real-time runner, the tests and the simulated twin all
drive it with their own time. Evaluation windows follow that time: a window runs for
`evaluation_time_s`, then the core asks (via `TickOutput.window_end`) for the tracker's
measurement and keeps walking with the same brain until `complete()` hands it over; the
learner is told the fitness (None when there is no valid one), proposes the next policy, and
the next window starts at the next tick (`TickOutput.window_started`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from firmware.brains.base import Brain, SensorReadings
from firmware.config import RobotConfig
from firmware.hal.status_led import LifeLed
from firmware.learning.base import Learner
from firmware.learning.fitness import FitnessWeights
from firmware.life import LifeMachine, LifeSettings
from firmware.runtime.checkpoint import Checkpoint
from firmware.runtime.learners import initial_genome, make_brain
from firmware.tracking import WindowMeasurement

# A window whose tracked duration is shorter than this fraction of the evaluation time was
# not (all) ours: the tracker restarted, lost the marker, or missed the start request.
MIN_TRACKED_FRACTION = 0.5


@dataclass(frozen=True)
class WindowEnd:
    """An evaluation window is over: fetch its measurement and call `complete(index, ...)`."""

    index: int
    started_s: float
    ended_s: float
    light_mean: float | None


@dataclass(frozen=True)
class TickOutput:
    """What one tick produces: hinge targets (rad), the LED colour and window events."""

    targets_rad: NDArray[np.float64]
    led: LifeLed
    window_started: int | None = None  # evaluation index whose window starts at this tick
    window_end: WindowEnd | None = None


@dataclass(frozen=True)
class Evaluation:
    """The outcome of one window, and the checkpoint to save now."""

    index: int
    fitness: float | None
    reason: str  # "ok", or why there is no fitness
    checkpoint: Checkpoint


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
        self.weights = FitnessWeights(
            config.fitness.path, config.fitness.displacement, config.fitness.light
        )
        self.evaluations = 0 if resumed is None else resumed.evaluations
        self.invalid_evaluations = 0 if resumed is None else resumed.invalid_evaluations
        self.best_fitness = None if resumed is None else resumed.best_fitness
        self.brain: Brain = make_brain(config, initial_genome(config, learner))
        self._last_t: float | None = None
        self._window_start: float | None = None
        self._start_pending = learner is not None
        self._awaiting: int | None = None
        self._light_sum = 0.0
        self._light_count = 0
        self.life = LifeMachine(LifeSettings.from_config(config))

    @property
    def awaiting(self) -> int | None:
        """The evaluation index whose measurement is awaited (None while a window runs)."""
        return self._awaiting

    def tick(self, t: float, sensors: SensorReadings) -> TickOutput:
        """Advance to time t (s): the brain's hinge targets and what to show and do."""
        dt = 1.0 / self.config.tick_rate_hz if self._last_t is None else t - self._last_t
        if dt <= 0.0:
            raise ValueError(f"RobotCore.tick: time went from {self._last_t} to {t}")
        self._last_t = t
        started = None
        if self._start_pending:
            self._start_pending = False
            self._window_start = t
            self._light_sum, self._light_count = 0.0, 0
            started = self.evaluations
        targets = self.brain.step(t, dt, sensors)
        ended = None
        if self._window_start is not None and self._awaiting is None:
            if sensors.light is not None:
                self._light_sum += sensors.light
                self._light_count += 1
            if t - self._window_start >= self.config.evaluation_time_s - 1e-9:
                light = self._light_sum / self._light_count if self._light_count else None
                ended = WindowEnd(self.evaluations, self._window_start, t, light)
                self._awaiting = self.evaluations
        return TickOutput(targets, self._led(t, sensors), started, ended)

    def _led(self, t: float, sensors: SensorReadings) -> LifeLed:
        evaluating = self._window_start is not None and self._awaiting is None
        return self.life.tick(t, sensors.light, evaluating, self.best_fitness).led

    def fitness_of(
        self, measurement: WindowMeasurement | None, light_mean: float | None
    ) -> tuple[float | None, str]:
        """The window's fitness (robot-baby mix), or None and the reason it is invalid."""
        if measurement is None:
            return None, "no measurement from the tracking server"
        wanted = MIN_TRACKED_FRACTION * self.config.evaluation_time_s
        if measurement.duration_s < wanted:
            return None, f"tracked for {measurement.duration_s:.2f} s only (< {wanted:.2f} s)"
        light = min(max(light_mean or 0.0, 0.0), 1.0)
        return self.weights.score(
            measurement.path_length_m, measurement.displacement_m, light
        ), "ok"

    def complete(
        self, index: int, measurement: WindowMeasurement | None, light_mean: float | None
    ) -> Evaluation:
        """Tell the learner the window's fitness, switch to its next policy; the checkpoint."""
        if self.learner is None or self._awaiting != index:
            raise ValueError(f"RobotCore.complete: evaluation {index} is not awaited")
        fitness, reason = self.fitness_of(measurement, light_mean)
        self.learner.tell(fitness)
        self.evaluations += 1
        if fitness is None:
            self.invalid_evaluations += 1
        elif self.best_fitness is None or fitness > self.best_fitness:
            self.best_fitness = fitness
        self.brain = make_brain(self.config, self.learner.ask())
        self.brain.reset()
        self._awaiting = None
        self._start_pending = True
        return Evaluation(index, fitness, reason, self.checkpoint())

    def checkpoint(self) -> Checkpoint:
        """The state to save now."""
        return Checkpoint(
            robot=self.config.name,
            hinge_count=self.config.hinge_count,
            evaluations=self.evaluations,
            invalid_evaluations=self.invalid_evaluations,
            best_fitness=self.best_fitness,
            learner=None if self.learner is None else self.learner.state(),
        )
