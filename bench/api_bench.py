"""Arena API latency: 30 robots polling position + fitness at 2 Hz while fixes arrive at
camera rate (10 robots x 30 Hz, one batch per frame), against the real waitress server
(`python -m arena serve`) on loopback. Target: p99 <= 20 ms.

Run: .venv/bin/python bench/api_bench.py [--seconds 20] [--robots 30] [--hz 2]
"""

from __future__ import annotations

import argparse
import http.client
import json
import math
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

SERVE = (sys.executable, "-m", "arena", "serve")
CAMERA_HZ = 30.0
MOVING_ROBOTS = 10


def free_port() -> int:
    """A free TCP port on loopback."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def wait_until_up(port: int, process: subprocess.Popen[bytes]) -> None:
    """Block until the server answers /api/robots."""
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise SystemExit("the server exited during start-up")
        try:
            connection = http.client.HTTPConnection("127.0.0.1", port, timeout=1)
            connection.request("GET", "/api/robots")
            connection.getresponse().read()
            return
        except OSError:
            time.sleep(0.1)
    raise SystemExit("the server did not come up")


def push_fixes(port: int, key: str, stop: threading.Event, robots: int) -> int:
    """One batch of fixes per camera frame; returns the number of batches sent."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    headers = {"Content-Type": "application/json", "X-Arena-Key": key}
    frames = 0
    start = time.monotonic()
    while not stop.is_set():
        t = time.time()
        fixes = [
            {
                "marker": m,
                "x": 1.5 + 0.5 * math.cos(0.1 * t + m),
                "y": 1.1 + 0.5 * math.sin(0.1 * t + m),
                "heading": (0.1 * t + m) % math.tau - math.pi,
                "t": t,
            }
            for m in range(robots)
        ]
        connection.request("POST", "/api/tracking/fixes", json.dumps({"fixes": fixes}), headers)
        response = connection.getresponse()
        response.read()
        assert response.status == 200, response.status
        frames += 1
        delay = start + frames / CAMERA_HZ - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    return frames


def poll(port: int, marker: int, hz: float, stop: threading.Event, out: list[float]) -> None:
    """A robot asking for its position and fitness hz times a second (keep-alive)."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    period = 1.0 / hz
    next_t = time.monotonic() + (marker % 10) * period / 10  # spread the robots out
    while not stop.is_set():
        time.sleep(max(0.0, next_t - time.monotonic()))
        next_t += period
        for path in (f"/api/tracking/{marker}/position", f"/api/tracking/{marker}/fitness"):
            begin = time.perf_counter()
            connection.request("GET", path)
            response = connection.getresponse()
            response.read()
            out.append(time.perf_counter() - begin)
            assert response.status in (200, 409), (path, response.status)


def percentile(values: list[float], q: float) -> float:
    """The q-quantile (0..1) of values."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main() -> int:
    """Run the benchmark and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--robots", type=int, default=30)
    parser.add_argument("--hz", type=float, default=2.0)
    args = parser.parse_args()
    port = free_port()
    with tempfile.TemporaryDirectory() as data:
        server = subprocess.Popen(
            [
                *SERVE,
                "--host",
                "127.0.0.1",
                "--port",
                str(port),
                "--data",
                data,
                "--legacy-port",
                "0",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            wait_until_up(port, server)
            key = (Path(data) / "admin-key").read_text().strip()
            stop = threading.Event()
            frames: list[int] = []
            pusher = threading.Thread(
                target=lambda: frames.append(push_fixes(port, key, stop, MOVING_ROBOTS))
            )
            pusher.start()
            time.sleep(1.0)  # every moving robot is known before the robots start asking
            latencies: list[list[float]] = [[] for _ in range(args.robots)]
            pollers = [
                threading.Thread(target=poll, args=(port, m % MOVING_ROBOTS, args.hz, stop, out))
                for m, out in enumerate(latencies)
            ]
            for thread in pollers:
                thread.start()
            time.sleep(args.seconds)
            stop.set()
            for thread in [*pollers, pusher]:
                thread.join()
        finally:
            server.terminate()
            server.wait(20)
    values = [v for out in latencies for v in out]
    camera_rate = frames[0] / (args.seconds + 1.0) if frames else 0.0
    print(f"{args.robots} robots x {args.hz:g} Hz (position + fitness), {MOVING_ROBOTS} robots")
    print(f"pushed at {camera_rate:.1f} frames/s (target {CAMERA_HZ:g}), {args.seconds:g} s")
    print(f"requests: {len(values)} ({len(values) / args.seconds:.0f}/s)")
    print(
        f"latency ms: p50 {1000 * statistics.median(values):.2f}  "
        f"p99 {1000 * percentile(values, 0.99):.2f}  max {1000 * max(values):.2f}  "
        f"(target p99 <= 20)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
