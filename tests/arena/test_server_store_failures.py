"""A store that fails or is locked loses nothing and answers 503 with Retry-After, not 500."""

from __future__ import annotations

import sqlite3
from dataclasses import replace
from pathlib import Path

import pytest

from arena.fix import Fix
from arena.server.app import create_app, service_of
from arena.server.config import ServerConfig
from arena.server.store import Store
from arena.server.tracker import Tracker
from arena.server.trails import TrailParams
from tests.arena.server_fixtures import ADMIN, TRACKER, fix, keyed_config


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
    finally:
        service.close()
