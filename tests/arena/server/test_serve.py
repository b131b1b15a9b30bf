"""`python -m arena serve` as a real process: defaults, and restarts that keep the trails."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

import pytest

from tests.waiting import SAFETY_TIMEOUT_S, wait_until

SERVE = (sys.executable, "-m", "arena", "serve")


SERVING = re.compile(r"arena server on http://127\.0\.0\.1:(\d+)/")


class Served:
    """One `python -m arena serve` process; port 0 lets the OS pick (read from its log)."""

    def __init__(self, port: int, data: Path, *extra: str) -> None:
        self.process = subprocess.Popen(
            [*SERVE, "--host", "127.0.0.1", "--port", str(port), "--data", str(data), *extra],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        wait_until(lambda: self._serving_port() or self.process.poll() is not None, "serving")
        found = self._serving_port()
        if found is None:
            raise AssertionError(self.stop(signal.SIGKILL))
        self.port = found

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.lines.append(line)

    def _serving_port(self) -> int | None:
        for line in list(self.lines):
            match = SERVING.search(line)
            if match:
                return int(match.group(1))
        return None

    def call(self, method: str, path: str, body: Any = None, key: str | None = None) -> Any:
        request = urllib.request.Request(
            f"http://127.0.0.1:{self.port}{path}",
            data=None if body is None else json.dumps(body).encode(),
            method=method,
            headers={"Content-Type": "application/json", **({"X-Arena-Key": key} if key else {})},
        )
        with urllib.request.urlopen(request, timeout=SAFETY_TIMEOUT_S) as response:
            return json.load(response)

    def stop(self, how: signal.Signals) -> str:
        self.process.send_signal(how)
        self.process.wait(timeout=SAFETY_TIMEOUT_S)
        self._reader.join(SAFETY_TIMEOUT_S)
        return "".join(self.lines)


def flushed_last_fix(data: Path, marker: int) -> float | None:
    """The time of the robot's last fix as the store on disk has it."""
    with contextlib.closing(
        sqlite3.connect(f"file:{data / 'arena.sqlite3'}?mode=ro", uri=True)
    ) as store:
        row = store.execute("SELECT last_t FROM robots WHERE marker = ?", (marker,)).fetchone()
    return None if row is None else float(row[0])


def test_serve_without_config_restarts_with_its_trails(tmp_path: Path) -> None:
    data = tmp_path / "arena-data"
    first = Served(0, data, "--legacy-port", "0")
    port = first.port  # the restarts come back on the same port, as robots expect
    key = (data / "admin-key").read_text().strip()
    now = time.time()
    walk = [
        {"marker": 6, "x": 1.0 + 0.01 * i, "y": 1.0, "heading": 0.0, "t": now + 0.1 * i}
        for i in range(40)
    ]
    first.call("POST", "/api/tracking/fixes", {"fixes": walk[:5]}, key)
    first.call("POST", "/api/tracking/6/start")  # no keys configured: robots are open
    first.call("POST", "/api/tracking/fixes", {"fixes": walk[5:]}, key)
    first.call("POST", "/api/robots/6/state", {"state": "evaluating"})
    before = first.call("GET", "/api/tracking/6/fitness")
    output = first.stop(signal.SIGTERM)
    assert first.process.returncode == 0
    assert f"http://127.0.0.1:{port}/" in output and str(data) in output

    second = Served(port, data, "--legacy-port", "0")
    after = second.call("GET", "/api/tracking/6/fitness")
    assert after["start"] == before["start"]
    assert after["path"] == before["path"] and after["displacement"] == before["displacement"]
    robot = second.call("GET", "/api/robots")["robots"][0]
    assert robot["state"] == "evaluating"
    assert robot["position"]["x"] == pytest.approx(1.39, abs=0.02)
    more = [
        {"marker": 6, "x": 1.4 + 0.01 * i, "y": 1.0, "heading": 0.0, "t": now + 4.0 + 0.1 * i}
        for i in range(1, 21)
    ]
    second.call("POST", "/api/tracking/fixes", {"fixes": more}, key)
    moved = second.call("GET", "/api/tracking/6/fitness")
    wait_until(lambda: flushed_last_fix(data, 6) == more[-1]["t"], "the store's flush")
    second.stop(signal.SIGKILL)

    third = Served(port, data, "--legacy-port", "0")
    try:
        kept = third.call("GET", "/api/tracking/6/fitness")
        assert kept["path"] == moved["path"] and kept["start"] == before["start"]
        assert kept["path"] > before["path"] + 0.15
    finally:
        third.stop(signal.SIGTERM)


def test_serve_reports_bad_flags_and_busy_ports_without_a_traceback(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        result = subprocess.run(
            [*SERVE, "--host", "127.0.0.1", "--port", str(port), *("--data", str(tmp_path))],
            capture_output=True,
            text=True,
            timeout=SAFETY_TIMEOUT_S,
        )
    assert result.returncode == 1
    assert "error:" in result.stderr and "Traceback" not in result.stderr
    config = tmp_path / "arena.toml"
    config.write_text("[arena]\nsize_x_m = -3\n")
    result = subprocess.run(
        [*SERVE, "--config", str(config)],
        capture_output=True,
        text=True,
        timeout=SAFETY_TIMEOUT_S,
        env={**os.environ},
    )
    assert result.returncode == 2
    assert "size_x_m" in result.stderr and "Traceback" not in result.stderr
    cal = str(tmp_path / "missing.json")
    result = subprocess.run(
        [*SERVE, "--data", str(tmp_path), "--port", "0", "--camera", "0", "--calibration", cal],
        capture_output=True,
        text=True,
        timeout=SAFETY_TIMEOUT_S,
    )
    assert result.returncode == 1
    assert "camera" in result.stderr and "Traceback" not in result.stderr
