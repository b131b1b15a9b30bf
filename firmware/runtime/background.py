"""The run's background work: tracking requests on one thread, checkpoint writes on another.

Requests go in order (start, state, fetch), each bounded by the client's timeouts; a
checkpoint never waits behind them, so an arena that hangs cannot hold a learned gait back.
On stop every pending checkpoint is written, requests not yet begun are dropped and the one
in flight gets a bounded wait (the process exits under it if it must).
"""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

from firmware.navigation.arena_view import ArenaView
from firmware.runtime.checkpoint import Checkpoint, save_checkpoint
from firmware.runtime.core import WindowEnd
from firmware.runtime.logs import log_event
from firmware.tracking import TrackingClient, WindowMeasurement


@dataclass
class Job:
    kind: str  # "start", "fetch", "save", "state"
    index: int = 0
    state: str = ""
    window: WindowEnd | None = None
    checkpoint: Checkpoint | None = None


@dataclass
class Result:
    window: WindowEnd
    measurement: WindowMeasurement | None
    error: str | None
    arena: ArenaView | None = None  # what a navigating robot asked the arena (want_arena)


_T = TypeVar("_T")


def _serve(
    items: queue.Queue[_T | None],
    handle: Callable[[_T], None],
    kind: Callable[[_T], str],
    logger: logging.Logger,
) -> None:
    """Handle queued items until a None; a worker must outlive any single failure."""
    while True:
        item = items.get()
        if item is None:
            return
        try:
            handle(item)
        except Exception as error:
            log_event(logger, "worker_error", logging.ERROR, job=kind(item), error=str(error))


@dataclass
class TrackingWorker:
    """Tracking requests and checkpoint writes off the tick thread, each on its own thread."""

    client: TrackingClient | None
    checkpoint_path: Path
    logger: logging.Logger
    jobs: queue.Queue[Job | None] = field(default_factory=queue.Queue)
    saves: queue.Queue[Checkpoint | None] = field(default_factory=queue.Queue)
    results: queue.Queue[Result] = field(default_factory=queue.Queue)
    # A navigating robot also asks the arena where the mating area and the other robots are.
    want_arena: bool = False

    def __post_init__(self) -> None:
        self._network = threading.Thread(target=self._requests, name="tracking", daemon=True)
        self._saver = threading.Thread(target=self._checkpoints, name="checkpoints", daemon=True)
        self._network.start()
        self._saver.start()

    def submit(self, job: Job) -> None:
        """Queue a job: a checkpoint to the writer, anything else to the network thread."""
        if job.kind == "save":
            if job.checkpoint is not None:
                self.saves.put(job.checkpoint)
        else:
            self.jobs.put(job)

    def _requests(self) -> None:
        _serve(self.jobs, self._request, lambda job: job.kind, self.logger)

    def _checkpoints(self) -> None:
        _serve(self.saves, self._save, lambda _: "save", self.logger)

    def _save(self, checkpoint: Checkpoint) -> None:
        save_checkpoint(self.checkpoint_path, checkpoint)
        log_event(
            self.logger,
            "checkpoint_saved",
            evaluations=checkpoint.evaluations,
            path=str(self.checkpoint_path),
        )

    def _request(self, job: Job) -> None:
        client = self.client
        if job.kind == "start" and client is not None:
            if not client.start_window():
                log_event(
                    self.logger,
                    "tracking_start_failed",
                    logging.WARNING,
                    index=job.index,
                    error=client.last_error,
                )
        elif job.kind == "state" and client is not None:
            if not client.report_state(job.state):
                log_event(
                    self.logger,
                    "state_report_failed",
                    logging.WARNING,
                    state=job.state,
                    error=client.last_error,
                )
        elif job.kind == "fetch" and job.window is not None:
            measurement = client.fetch_measurement() if client is not None else None
            error = None if client is None else client.last_error
            arena = client.fetch_arena() if self.want_arena and client is not None else None
            self.results.put(Result(job.window, measurement, error, arena))

    def stop(self, network_wait_s: float) -> int:
        """Write every pending checkpoint, drop requests not yet begun, give the one in flight
        `network_wait_s`; the number of requests dropped."""
        dropped = 0
        while True:
            try:
                job = self.jobs.get_nowait()
            except queue.Empty:
                break
            dropped += job is not None
        self.jobs.put(None)
        self.saves.put(None)
        self._saver.join()
        self._network.join(network_wait_s)
        if dropped:
            log_event(self.logger, "requests_dropped", count=dropped)
        return dropped
