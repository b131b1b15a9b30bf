"""`python -m arena serve` as a real process: defaults, and restarts that keep the trails."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

import pytest

SERVE = (sys.executable, "-m", "arena", "serve")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


class Served:
    """One `python -m arena serve` process."""

    def __init__(self, port: int, data: Path, *extra: str) -> None:
        self.port = port
        self.process = subprocess.Popen(
            [*SERVE, "--host", "127.0.0.1", "--port", str(port), "--data", str(data), *extra],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        deadline = time.monotonic() + 30
        while True:
            try:
                self.call("GET", "/api/robots")
                return
            except (urllib.error.URLError, ConnectionError):
                if self.process.poll() is not None or time.monotonic() > deadline:
                    raise AssertionError(self.stop(signal.SIGKILL)) from None
                time.sleep(0.1)

    def call(self, method: str, path: str, body: Any = None, key: str | None = None) -> Any:
        request = urllib.request.Request(
            f"http://127.0.0.1:{self.port}{path}",
            data=None if body is None else json.dumps(body).encode(),
            method=method,
            headers={"Content-Type": "application/json", **({"X-Arena-Key": key} if key else {})},
        )
        with urllib.request.urlopen(request, timeout=5) as response:
            return json.load(response)

    def stop(self, how: signal.Signals) -> str:
        self.process.send_signal(how)
        output, _ = self.process.communicate(timeout=20)
        return output


def test_serve_without_config_restarts_with_its_trails(tmp_path: Path) -> None:
    data = tmp_path / "arena-data"
    port = free_port()
    first = Served(port, data, "--legacy-port", "0")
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
    time.sleep(1.0)  # longer than the store's flush interval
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
            timeout=30,
        )
    assert result.returncode == 1
    assert "error:" in result.stderr and "Traceback" not in result.stderr
    config = tmp_path / "arena.toml"
    config.write_text("[arena]\nsize_x_m = -3\n")
    result = subprocess.run(
        [*SERVE, "--config", str(config)],
        capture_output=True,
        text=True,
        timeout=30,
        env={**os.environ},
    )
    assert result.returncode == 2
    assert "size_x_m" in result.stderr and "Traceback" not in result.stderr
    cal = str(tmp_path / "missing.json")
    result = subprocess.run(
        [*SERVE, "--data", str(tmp_path), "--port", "0", "--camera", "0", "--calibration", cal],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 1
    assert "camera" in result.stderr and "Traceback" not in result.stderr
