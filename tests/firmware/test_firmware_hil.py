"""Hardware in the loop with mocked buses: the REAL firmware process, recorded pulse trains,
I2C faults, kill -9 and resume from the checkpoint, SIGTERM relaxes, the watchdog relaxes."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from firmware.config import load_config
from firmware.learning.rlpower import RLPower
from tests.firmware.tracking_server import FakeTracker

ROOT = Path(__file__).resolve().parents[2]

CONFIG = """
name = "hil"
marker_id = 5
evaluation_time_s = {evaluation}
arena_key = "key5"

[tracking]
url = "{url}"
timeout_s = 0.5
retries = 1

[hardware]
servo_backend = "{backend}"
light = "pcf8591"
ramp_time_s = 0.5

[hardware.led]
enabled = {led}

[[hardware.servos]]
channel = {c0}
pulse_at_minus_us = 900.0
pulse_at_zero_us = 1500.0
pulse_at_plus_us = 2100.0

[[hardware.servos]]
channel = {c1}
inverted = true

[[hardware.servos]]
channel = {c2}
trim_deg = 5.0

[paths]
checkpoint = "checkpoint.json"
log = "firmware.log"
heartbeat = "heartbeat"
"""


def _write(
    tmp: Path, backend: str = "pca9685", url: str = "http://127.0.0.1:9", evaluation: float = 30.0
) -> Path:
    channels = (17, 27, 22) if backend == "pigpio" else (0, 1, 5)
    text = CONFIG.format(
        evaluation=evaluation,
        url=url,
        backend=backend,
        led="true" if backend == "pigpio" else "false",
        c0=channels[0],
        c1=channels[1],
        c2=channels[2],
    )
    path = tmp / "robot.toml"
    path.write_text(text)
    return path


def _firmware(config: Path, *args: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "firmware", "run", "--config", str(config), *args],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def _records(path: Path) -> list[tuple[float, int, int]]:
    with path.open() as handle:
        return [
            (float(r["time_s"]), int(r["channel"]), int(r["pulse_us"]))
            for r in csv.DictReader(handle)
        ]


def _log(tmp: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (tmp / "firmware.log").read_text().splitlines()]


def _wait(predicate: Any, timeout_s: float) -> None:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError("timed out")


def test_pulse_trains_follow_the_policy_at_50_hz_in_the_calibrated_range(tmp_path: Path) -> None:
    config_path = _write(tmp_path)
    record = tmp_path / "pulses.csv"
    process = _firmware(config_path, "--mock", "--duration", "3", "--record", str(record))
    assert process.wait(timeout=20) == 0
    rows = _records(record)
    config = load_config(config_path)
    for calibration in config.hardware.calibrations:
        train = [(t, p) for t, c, p in rows if c == calibration.channel]
        on = [(t, p) for t, p in train if p != 0]
        low, high = calibration.safe_pulse_range_us
        assert all(low - 0.5 <= p <= high + 0.5 for _, p in on)
        intervals = np.diff([t for t, _ in on])
        assert abs(float(np.median(intervals)) - 0.02) < 0.002
        assert float(np.percentile(intervals, 99)) < 0.03
        assert len(on) > 2.3 * 50  # every tick after the staggered, ramped start
        assert train[-1][1] == 0  # relaxed at the end
        assert len({p for _, p in on}) > 5  # the policy moves the servo
    stop = next(e for e in _log(tmp_path) if e["event"] == "stop")
    assert stop["reason"] == "duration" and stop["overruns"] <= 3


def test_i2c_faults_make_readings_stale_and_the_loop_keeps_running(tmp_path: Path) -> None:
    config_path = _write(tmp_path)
    record = tmp_path / "pulses.csv"
    process = _firmware(
        config_path,
        "--mock",
        "--duration",
        "3",
        "--record",
        str(record),
        "--mock-fault",
        "stuck:1.0:2.0",
        "--mock-fault",
        "nack:0.3:2.0:3.0",
    )
    assert process.wait(timeout=20) == 0
    events = _log(tmp_path)
    kinds = [(e["event"], e.get("sensor")) for e in events]
    assert ("sensor_stale", "light") in kinds and ("sensor_fresh", "light") in kinds
    stale_at = [e["t"] for e in events if e["event"] == "sensor_stale"]
    assert min(stale_at) >= 0.99
    ticks_in_fault = [t for t, c, p in _records(record) if c == 0 and 1.0 <= t < 2.0]
    assert len(ticks_in_fault) >= 40  # still ticking (at 50 Hz) while the bus hangs
    stop = next(e for e in events if e["event"] == "stop")
    assert stop["ticks"] + stop["skipped"] >= 150  # the loop ran the whole 3 s
    assert stop["ticks"] >= 120 and stop["servo_write_failures"] > 0


def test_sigterm_relaxes_the_servos(tmp_path: Path) -> None:
    config_path = _write(tmp_path)
    record = tmp_path / "pulses.csv"
    process = _firmware(config_path, "--mock", "--record", str(record))
    time.sleep(1.5)
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=10) == 0
    rows = _records(record)
    for channel in (0, 1, 5):
        assert [p for _, c, p in rows if c == channel][-1] == 0
    stop = next(e for e in _log(tmp_path) if e["event"] == "stop")
    assert stop["reason"] == "SIGTERM"


def test_kill_9_and_restart_resumes_learning_from_the_checkpoint(tmp_path: Path) -> None:
    with FakeTracker(key="key5") as tracker:
        config_path = _write(tmp_path, url=tracker.url, evaluation=0.4)
        checkpoint = tmp_path / "checkpoint.json"
        first = _firmware(config_path, "--mock", "--no-watchdog")

        def evaluations() -> int:
            try:
                return int(json.loads(checkpoint.read_text())["evaluations"])
            except (OSError, ValueError):
                return 0

        _wait(lambda: evaluations() >= 3, 15)
        first.send_signal(signal.SIGKILL)
        first.wait(timeout=5)
        saved = json.loads(checkpoint.read_text())
        done = saved["evaluations"]
        log_lines = len(_log(tmp_path))
        second = _firmware(config_path, "--mock", "--duration", "1.5", "--no-watchdog")
        assert second.wait(timeout=20) == 0
    events = _log(tmp_path)[log_lines:]
    start = next(e for e in events if e["event"] == "start")
    assert start["resumed_evaluations"] == done
    first_window = next(e for e in events if e["event"] == "window_start")
    assert first_window["index"] == done
    told = [e for e in events if e["event"] == "evaluation"]
    assert told and told[0]["index"] == done and all(e["valid"] for e in told)
    # The resumed learner is exactly the checkpointed one, told the logged fitnesses.
    learner = RLPower.from_state(saved["learner"])
    for evaluation in told:
        learner.tell(evaluation["fitness"])
    final = json.loads(checkpoint.read_text())
    assert final["evaluations"] == done + len(told)
    assert final["learner"] == json.loads(json.dumps(learner.state()))
    assert all(key == "key5" for _, _, key in tracker.requests)


def test_kill_9_makes_the_watchdog_relax_pigpio_servos(tmp_path: Path) -> None:
    port_file, pulses = tmp_path / "port", tmp_path / "pigpiod.csv"
    daemon = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "firmware.hal.mock_pigpiod",
            "--port",
            "0",
            "--port-file",
            str(port_file),
            "--log",
            str(pulses),
        ],
        cwd=ROOT,
        stderr=subprocess.DEVNULL,
    )
    try:
        _wait(port_file.exists, 10)
        port = port_file.read_text().strip()
        config_path = _write(tmp_path, backend="pigpio")
        firmware = _firmware(config_path, "--mock", "--pigpiod", f"127.0.0.1:{port}")
        _wait(lambda: "watchdog_armed" in _text(tmp_path / "watchdog.log"), 15)
        time.sleep(1.5)
        firmware.send_signal(signal.SIGKILL)
        killed_at = time.monotonic()
        firmware.wait(timeout=5)
        time.sleep(1.0)
        rows = [line.split(",") for line in pulses.read_text().splitlines()[1:]]
        for gpio in (17, 27, 22):
            train = [(float(t), int(p)) for t, g, p in rows if int(g) == gpio]
            assert any(p for _, p in train), f"GPIO {gpio} never pulsed"
            last_time, last_pulse = train[-1]
            assert last_pulse == 0, f"GPIO {gpio} still driven after kill -9"
            assert last_time - killed_at < 0.6
    finally:
        daemon.terminate()
        daemon.wait(timeout=5)
    watchdog = [json.loads(line) for line in _text(tmp_path / "watchdog.log").splitlines()]
    relaxed = [e for e in watchdog if e["event"] == "watchdog_relaxed"]
    assert relaxed and relaxed[0]["reason"] == "firmware process died"
    _wait(lambda: "watchdog_stop" in _text(tmp_path / "watchdog.log"), 5)  # it exits too


def _text(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""
