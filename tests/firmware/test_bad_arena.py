"""The firmware against an arena that lies, hangs or cannot be found: invalid windows with a
reason, bounded name resolution, checkpoints that never wait behind the network, a bounded stop."""

from __future__ import annotations

import logging
import threading
from pathlib import Path

from firmware.brains.base import SensorReadings
from firmware.name_resolution import BoundedResolver
from firmware.runtime.background import Job, TrackingWorker
from firmware.runtime.checkpoint import Checkpoint, load_checkpoint
from firmware.runtime.core import RobotCore
from firmware.runtime.learners import make_learner
from firmware.tracking import TrackingClient, WindowMeasurement
from tests.firmware.runtime.test_runtime import _config
from tests.firmware.tracking_server import FakeTracker
from tests.waiting import SAFETY_TIMEOUT_S, wait_until


def _ended_core(tmp_path: Path) -> tuple[RobotCore, int]:
    config = _config(tmp_path)
    core = RobotCore(config, make_learner(config))
    for k in range(200):
        end = core.tick(k * 0.02, SensorReadings(light=0.4)).window_end
        if end is not None:
            return core, end.index
    raise AssertionError("no window ended")


def test_an_absurd_fitness_is_an_invalid_window_not_a_crash(tmp_path: Path) -> None:
    core, index = _ended_core(tmp_path)
    evaluation = core.complete(index, WindowMeasurement(1e308, 1e308, 1.0), 0.4)
    assert evaluation.fitness is None
    assert "not a walking robot" in evaluation.reason and "1e+308" in evaluation.reason
    assert core.invalid_evaluations == 1
    fast = core.fitness_of(WindowMeasurement(0.5, 2.0, 1.0), 0.4)
    assert fast[0] is None and "path 2 m in 1 s" in fast[1]
    assert core.fitness_of(WindowMeasurement(0.05, 0.1, 1.0), 0.4)[0] is not None


class _Blocked:
    """A name lookup (or request) that hangs until released."""

    def __init__(self) -> None:
        self.release = threading.Event()
        self.calls = 0

    def lookup(self, host: str, port: int) -> str:
        self.calls += 1
        self.release.wait(SAFETY_TIMEOUT_S)
        return "127.0.0.1"


def test_an_unresolvable_arena_name_costs_a_bounded_wait() -> None:
    blocked = _Blocked()
    resolver = BoundedResolver(timeout_s=0.05, lookup=blocked.lookup)
    client = TrackingClient(
        "http://arena.invalid:8080",
        1,
        timeout_s=0.05,
        retries=2,
        sleep=lambda s: None,
        resolver=resolver,
    )
    answers: list[bool] = []
    caller = threading.Thread(target=lambda: answers.append(client.start_window()))
    caller.start()
    caller.join(SAFETY_TIMEOUT_S)  # the lookup is still hanging: only the bound ended the call
    try:
        assert answers == [False]
        assert "cannot resolve arena.invalid within 0.05 s" in (client.last_error or "")
        assert blocked.calls == 1  # the retries waited on the same lookup, no new threads
    finally:
        blocked.release.set()


def test_a_resolved_name_reaches_the_arena() -> None:
    with FakeTracker() as tracker:
        port = tracker.url.rsplit(":", 1)[1]
        resolver = BoundedResolver(timeout_s=5.0, lookup=lambda host, p: "127.0.0.1")
        client = TrackingClient(f"http://arena.test:{port}", 3, timeout_s=5.0, resolver=resolver)
        assert client.start_window() and client.fetch_measurement() is not None


class _HangingClient(TrackingClient):
    def __init__(self) -> None:
        super().__init__("http://127.0.0.1:9", 1)
        self.release = threading.Event()
        self.started = threading.Event()
        self.calls = 0

    def start_window(self) -> bool:
        self.calls += 1
        self.started.set()
        self.release.wait(SAFETY_TIMEOUT_S)
        return False


def _checkpoint(evaluations: int) -> Checkpoint:
    return Checkpoint("spider9", 8, evaluations, 0, None, None)


def test_checkpoints_do_not_wait_behind_a_hanging_arena(tmp_path: Path) -> None:
    client = _HangingClient()
    path = tmp_path / "cp.json"
    worker = TrackingWorker(client, path, logging.getLogger("test"))
    try:
        worker.submit(Job("start", 0))
        wait_until(client.started.is_set, "the request in flight")
        worker.submit(Job("save", checkpoint=_checkpoint(3)))
        wait_until(path.exists, "the checkpoint, while the request hangs")
        worker.submit(Job("start", 1))
        worker.submit(Job("save", checkpoint=_checkpoint(4)))
        assert worker.stop(network_wait_s=0.01) == 1  # the second start was dropped
        saved = load_checkpoint(path, "spider9", 8)
        assert saved is not None and saved.evaluations == 4  # every pending save was written
        assert client.calls == 1
    finally:
        client.release.set()
