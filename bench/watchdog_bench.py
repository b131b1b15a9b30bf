"""Watchdog figure: how long after kill -9 of the firmware its servos stop being driven.

The real `firmware run --mock --pigpiod` process drives three servos through a mock pigpiod
(which logs every pulse change with time.monotonic, the same clock in every process); the
firmware is killed with SIGKILL and the watchdog process must switch every servo off through
its own pigpiod connection. Prints each trial's latency (kill -> last servo off), the median
and the worst.

Run: .venv/bin/python bench/watchdog_bench.py [--trials 5]
Target (issue 4): every servo off within 0.6 s of kill -9 (10-20 ms typical on a quiet machine).
"""

from __future__ import annotations

import argparse
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from firmware.config import PathsConfig, config_for_body, write_config
from genome.formats import read_zoo

ROOT = Path(__file__).resolve().parent.parent
GPIOS = (17, 18, 27)  # the first three of the 2016 robot's servo GPIOs


def wait(predicate: object, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():  # type: ignore[operator]
        if time.monotonic() > deadline:
            raise SystemExit("watchdog bench: timed out waiting for the firmware")
        time.sleep(0.02)


def text(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""


def pulse_rows(path: Path) -> list[tuple[float, int, int]]:
    rows = []
    for line in text(path).splitlines()[1:]:
        t, gpio, pulse = line.split(",")
        rows.append((float(t), int(gpio), int(pulse)))
    return rows


def trial(folder: Path) -> float:
    """One kill -9; seconds from the kill to the last servo switched off."""
    port_file, pulses = folder / "port", folder / "pigpiod.csv"
    daemon = subprocess.Popen(
        [
            *(sys.executable, "-m", "firmware.hal.mock.pigpiod", "--port", "0"),
            *("--port-file", str(port_file), "--log", str(pulses)),
        ],
        cwd=ROOT,
        stderr=subprocess.DEVNULL,
    )
    try:
        wait(port_file.exists)
        port = port_file.read_text().strip()
        body = read_zoo("snake5").body
        servos = config_for_body(body, "bench", 5, servo_backend="pigpio").hardware.servos
        config = config_for_body(
            body, "bench", 5, servo_backend="pigpio", servos=servos[: len(GPIOS)]
        ).replace(
            paths=PathsConfig(folder / "cp.json", folder / "firmware.log", folder / "heartbeat")
        )
        write_config(config, folder / "robot.toml")
        firmware = subprocess.Popen(
            [
                *(sys.executable, "-m", "firmware", "run", "--mock"),
                *("--config", str(folder / "robot.toml"), "--pigpiod", f"127.0.0.1:{port}"),
            ],
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        wait(lambda: "watchdog_armed" in text(folder / "watchdog.log"))
        wait(lambda: {g for _, g, p in pulse_rows(pulses) if p} >= set(GPIOS))
        time.sleep(0.5)  # steady driving
        firmware.send_signal(signal.SIGKILL)
        killed_at = time.monotonic()
        firmware.wait()
        wait(lambda: "watchdog_relaxed" in text(folder / "watchdog.log"))
        rows = pulse_rows(pulses)
        offs = [max(t for t, g, p in rows if g == gpio and p == 0) for gpio in GPIOS]
        return max(offs) - killed_at
    finally:
        daemon.terminate()
        daemon.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5, help="kill -9 trials (default 5)")
    args = parser.parse_args()
    latencies = []
    for index in range(args.trials):
        with tempfile.TemporaryDirectory(prefix="watchdog-bench-") as folder:
            latency = trial(Path(folder))
        latencies.append(latency)
        print(f"trial {index + 1}: servos off {latency * 1e3:.1f} ms after kill -9", flush=True)
    print(
        f"kill -9 -> servos off: median {statistics.median(latencies) * 1e3:.1f} ms, "
        f"worst {max(latencies) * 1e3:.1f} ms over {len(latencies)} trials (target < 600 ms)"
    )


if __name__ == "__main__":
    main()
