"""The Pi's plugs of the robot loop: the HTTP worker tracks windows, the log tells events."""

from __future__ import annotations

import logging
from collections.abc import Iterator

from firmware.learning.base import Learner
from firmware.mating.agent import MatingAgent
from firmware.runtime.background import Job, TrackingWorker
from firmware.runtime.core import Evaluation, RobotCore, WindowEnd
from firmware.runtime.logs import log_event
from firmware.runtime.loop import Measured, QuietEvents
from firmware.runtime.mating_step import mating_step


class WorkerTracking:
    """Windows tracked by the arena, through the tracking worker's thread."""

    def __init__(self, worker: TrackingWorker) -> None:
        self.worker = worker

    def start(self, index: int, t: float) -> None:
        """Restart the arena's window (a job for the worker)."""
        self.worker.submit(Job("start", index))

    def end(self, window: WindowEnd, t: float) -> None:
        """Fetch the window's measurement on the worker."""
        self.worker.submit(Job("fetch", window=window))

    def ready(self) -> Iterator[Measured]:
        """The measurements the worker has fetched."""
        results = self.worker.results
        while not results.empty():
            result = results.get_nowait()
            yield Measured(result.window, result.measurement, result.error, result.arena)


class LoggedEvents(QuietEvents):
    """The firmware's JSON log; checkpoints and state reports go to the worker."""

    def __init__(self, logger: logging.Logger, worker: TrackingWorker) -> None:
        self.logger = logger
        self.worker = worker

    def evaluated(self, measured: Measured, evaluation: Evaluation, core: RobotCore) -> None:
        """Log the evaluation and save the checkpoint it made."""
        log_event(
            self.logger,
            "evaluation",
            index=evaluation.index,
            fitness=evaluation.fitness,
            valid=evaluation.fitness is not None,
            reason=evaluation.reason,
            tracking_error=None if evaluation.fitness is not None else measured.error,
            evaluations=core.evaluations,
            best_fitness=core.best_fitness,
        )
        self.worker.submit(Job("save", checkpoint=evaluation.checkpoint))

    def window_started(self, index: int, t: float) -> None:
        """Log it."""
        log_event(self.logger, "window_start", index=index, t=round(t, 3))

    def window_abandoned(self, index: int, t: float) -> None:
        """Log it."""
        log_event(self.logger, "window_abandoned", index=index, t=round(t, 3))

    def window_ended(self, window: WindowEnd, t: float) -> None:
        """Log it."""
        log_event(
            self.logger,
            "window_end",
            index=window.index,
            t=round(t, 3),
            light_mean=window.light_mean,
        )

    def life_state(self, state: str, t: float) -> None:
        """Log it and tell the arena (its dashboard, and its mating server's eligibility)."""
        log_event(self.logger, "life_state", state=state, t=round(t, 3))
        self.worker.submit(Job("state", state=state))


class AgentMating:
    """The mating agent's thread, driven by the life state (firmware.runtime.mating_step)."""

    def __init__(self, agent: MatingAgent, learner: Learner | None, logger: logging.Logger) -> None:
        self.agent = agent
        self.learner = learner
        self.logger = logger

    def step(self, core: RobotCore, t: float) -> None:
        """Hand the agent's reports to the life machine; start or cancel rounds."""
        mating_step(core, self.learner, self.agent, self.logger)
