"""Shutdown figure: SIGTERM to exit of `firmware run --mock` while its arena hangs.

The arena is a loopback socket that accepts every connection and never answers, so each
tracking request waits its full timeout; the robot.toml has the firmware's own defaults
(timeout_s 2, retries 3). After `--settle` seconds of running (windows of 1 s, so start,
fetch and state requests are queued behind the hanging one) the process gets SIGTERM; the
time to its exit must stay inside tol-firmware.service's TimeoutStopSec (10 s), or systemd
kills it before its checkpoint is written.

Run: .venv/bin/python bench/shutdown_bench.py [--trials 3] [--settle 8]
"""

from __future__ import annotations

import argparse
import json
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from firmware.config import PathsConfig, TrackingConfig, config_for_body, write_config
from genome.formats import read_zoo

ROOT = Path(__file__).resolve().parent.parent
UNIT_STOP_TIMEOUT_S = 10.0


def hanging_arena() -> tuple[socket.socket, int]:
    """A listening socket whose connections are accepted and never answered."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(100)
    held: list[tuple[socket.socket, object]] = []

    def accept() -> None:
        while True:
            try:
                held.append(server.accept())
            except OSError:
                return

    threading.Thread(target=accept, daemon=True).start()
    return server, int(server.getsockname()[1])


def trial(settle_s: float) -> tuple[float, int]:
    """(seconds from SIGTERM to exit, requests the firmware dropped at stop)."""
    server, port = hanging_arena()
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        config = tmp / "robot.toml"
        robot = config_for_body(read_zoo("spider9").body, "bench", 5, evaluation_time_s=1.0)
        write_config(
            robot.replace(
                tracking=TrackingConfig(url=f"http://127.0.0.1:{port}"),  # default patience
                paths=PathsConfig(tmp / "cp.json", tmp / "firmware.log", tmp / "heartbeat"),
            ),
            config,
        )
        command = [sys.executable, "-m", "firmware", "run", "--config", str(config)]
        process = subprocess.Popen(
            [*command, "--mock", "--no-watchdog"],
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        time.sleep(settle_s)
        start = time.monotonic()
        process.send_signal(signal.SIGTERM)
        process.wait(120)
        took = time.monotonic() - start
        events = [json.loads(line) for line in (tmp / "firmware.log").read_text().splitlines()]
        dropped = sum(e.get("count", 0) for e in events if e.get("event") == "requests_dropped")
    server.close()
    return took, dropped


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--settle", type=float, default=8.0, help="seconds before SIGTERM")
    args = parser.parse_args()
    times = []
    for index in range(args.trials):
        took, dropped = trial(args.settle)
        times.append(took)
        print(f"trial {index + 1}: SIGTERM -> exit {took:.2f} s, {dropped} requests dropped")
    print(
        f"median {statistics.median(times):.2f} s, worst {max(times):.2f} s "
        f"(unit TimeoutStopSec {UNIT_STOP_TIMEOUT_S:g} s)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
