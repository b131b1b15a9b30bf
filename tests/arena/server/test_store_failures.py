"""A store that fails or is locked loses nothing, stalls no reader, and answers 503 with
Retry-After, not 500."""

from __future__ import annotations

import sqlite3
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import pytest

from arena.app import create_app, service_of
from arena.server.config import ServerConfig
from arena.server.store import RobotRow, Store
from arena.server.tracker import Tracker
from arena.server.trails import TrailParams
from arena.vision.pose_filter import Fix
from tests.arena.server_fixtures import ADMIN, TRACKER, fix, keyed_config
from tests.waiting import SAFETY_TIMEOUT_S, wait_until

EXACT = replace(ServerConfig(), trail=TrailParams(smoothing_s=0.0, deadband_m=0.0))


def test_a_failed_write_is_written_by_the_next_flush(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    config = replace(ServerConfig(), trail=TrailParams(smoothing_s=0.0, deadband_m=0.0))
    store = Store(tmp_path)
    tracker = Tracker(config, store, clock=lambda: 100.0)
    tracker.ingest([Fix(4, 1.0 + 0.1 * i, 0.5, 0.0, float(i)) for i in range(10)])
    written = store.write_trails

    def fail(*args: object) -> None:
        raise sqlite3.OperationalError("disk I/O error")

    monkeypatch.setattr(store, "write_trails", fail)
    with pytest.raises(sqlite3.OperationalError):
        tracker.flush()  # before: the fixes and totals of this flush were dropped here
    monkeypatch.setattr(store, "write_trails", written)
    tracker.flush()
    stored = {row.marker: row for row in store.robots()}
    assert stored[4].path == pytest.approx(0.9)
    assert stored[4].last is not None and stored[4].last.t == 9.0
    assert len(store.fixes(4, since=-1.0)) >= 2  # downsampled, but there
    store.close()


def test_a_locked_store_answers_503_with_retry_after(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    app = create_app(keyed_config(tmp_path / "data"))
    service = service_of(app)
    try:

        def locked(*args: object) -> None:
            raise sqlite3.OperationalError("database is locked")

        monkeypatch.setattr(service.store, "set_identity", locked)
        response = app.test_client().put("/api/robots/7", json={"name": "new"}, headers=ADMIN)
        assert response.status_code == 503
        assert response.headers["Retry-After"] == "1"
        assert "retry" in response.get_json()["error"]
        ok = app.test_client().post(
            "/api/tracking/fixes", json={"fixes": [fix(3, 1, 1, 0.0)]}, headers=TRACKER
        )
        assert ok.status_code < 500
        monkeypatch.undo()  # the store can write again
    finally:
        service.close()
    store = Store(tmp_path / "data")
    assert _row(store, 7).name == "new"  # the refused change was kept and written at close
    store.close()


def _seen_robot(store: Store) -> Tracker:
    """A tracker whose robot 4 has been seen, with all of it in the store."""
    tracker = Tracker(EXACT, store)
    tracker.ingest([Fix(4, 1.0 + 0.1 * i, 0.5, 0.0, float(i)) for i in range(10)])
    tracker.flush()
    return tracker


@contextmanager
def _locked(store: Store) -> Iterator[None]:
    """Another connection holds arena.sqlite3's write lock (as another process could)."""
    other = sqlite3.connect(store.path, isolation_level=None)
    other.execute("BEGIN EXCLUSIVE")
    try:
        yield
    finally:
        other.execute("COMMIT")
        other.close()


def _row(store: Store, marker: int) -> RobotRow:
    return {row.marker: row for row in store.robots()}[marker]


# Each write: the tracker call, the store method it ends in, and whether it landed.
WRITES: dict[str, tuple[Callable[[Tracker], object], str, Callable[[Store], bool]]] = {
    "register": (
        lambda t: t.register(4, "gecko", None),
        "set_identity",
        lambda s: _row(s, 4).name == "gecko",
    ),
    "set_state": (
        lambda t: t.set_state(4, "fertile"),
        "set_state",
        lambda s: _row(s, 4).state == "fertile",
    ),
    "start": (lambda t: t.start(4), "open_window", lambda s: s.count_evaluations(4) == 2),
}


def _in_thread(work: Callable[[], object], errors: list[BaseException]) -> threading.Event:
    """Run work in a daemon thread; the event is set when it has returned or raised."""
    done = threading.Event()

    def run() -> None:
        try:
            work()
        except BaseException as exc:  # reported by the test, not lost in the thread
            errors.append(exc)
        finally:
            done.set()

    threading.Thread(target=run, daemon=True).start()
    return done


@pytest.mark.parametrize("name", sorted(WRITES))
def test_readers_go_on_while_a_write_waits_for_a_locked_store(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str
) -> None:
    call, method, landed = WRITES[name]
    store = Store(tmp_path, busy_timeout_s=SAFETY_TIMEOUT_S)  # waits until the lock goes
    tracker = _seen_robot(store)
    in_store = threading.Event()
    real = getattr(store, method)

    def entering(*args: object) -> object:
        in_store.set()
        return real(*args)

    monkeypatch.setattr(store, method, entering)
    errors: list[BaseException] = []
    with _locked(store):
        written = _in_thread(lambda: call(tracker), errors)
        wait_until(in_store.is_set, f"{name} to reach the store")
        read = _in_thread(lambda: (tracker.robots(), tracker.position(4), tracker.state(4)), errors)
        # before: every reader waited on the tracker lock that the blocked write held
        wait_until(read.is_set, "the readers, while the store is locked")
        assert not written.is_set(), "the write should still wait for the lock"
    wait_until(written.is_set, f"{name} once the store is free")
    assert errors == []
    assert landed(store)
    store.close()


def test_changes_a_locked_store_refused_are_written_later_in_order(tmp_path: Path) -> None:
    store = Store(tmp_path, busy_timeout_s=0.0)  # a locked store refuses at once
    tracker = _seen_robot(store)
    with _locked(store):
        for write in (
            lambda: tracker.register(4, "gecko", None),
            lambda: tracker.set_state(4, "learning"),
            lambda: tracker.set_state(4, "fertile"),
            lambda: tracker.register(6, "spider9", None),  # a new robot: its window row too
        ):
            with pytest.raises(sqlite3.OperationalError, match="locked"):
                write()  # the API answers 503 with Retry-After 1
        tracker.ingest([Fix(6, 2.0, 1.5, 0.3, 20.0)])  # its window's start, seen
        with pytest.raises(sqlite3.OperationalError, match="locked"):
            tracker.flush()  # the Flusher logs this and tries again
        assert tracker.state(4) == "fertile"  # in memory at once all the same
    tracker.flush()
    assert (_row(store, 4).name, _row(store, 4).state) == ("gecko", "fertile")
    assert _row(store, 6).name == "spider9"
    window = store.open_evaluation(6)
    assert window is not None and (window.window.x, window.window.y) == (2.0, 1.5)
    assert _row(store, 6).last is not None
    store.close()
