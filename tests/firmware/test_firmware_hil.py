"""Hardware in the loop with mocked buses: the REAL firmware process, recorded pulse trains,
I2C faults, kill -9 and resume from the checkpoint, SIGTERM relaxes, the watchdog relaxes.

The processes run in real time on a machine that may be busy, so these tests assert what holds
however they are scheduled (every tick commands every servo, the loop covers its whole
deadline grid, servos end relaxed) and wait on events, never on a sleep. How well the loop
keeps time (jitter, overruns) and how fast the watchdog relaxes are figures of
bench/firmware_bench.py and bench/watchdog_bench.py; the runner's deadline arithmetic is
tested on a manual clock in test_runtime.py.
"""

from __future__ import annotations

import contextlib
import csv
import json
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from firmware.config import load_config
from firmware.credentials import generate_key_file
from firmware.learning.rlpower import RLPower
from firmware.runtime.heartbeat import RUNNING, read_beat
from tests.firmware.tracking_server import FakeTracker
from tests.waiting import SAFETY_TIMEOUT_S, wait_until

ROOT = Path(__file__).resolve().parents[2]
GRID_TICKS_3_S = 151  # deadlines 0, 0.02, ..., 3.0 s of a 3 s run

CONFIG = """
name = "hil"
marker_id = 5
evaluation_time_s = {evaluation}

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
key = "robot.key"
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
    if not (tmp / "robot.key").exists():
        generate_key_file(tmp / "robot.key")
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


def _heartbeat_running(tmp: Path) -> bool:
    beat = read_beat(tmp / "heartbeat")
    return beat is not None and beat.state == RUNNING and beat.counter > 0


def test_pulse_trains_follow_the_policy_on_every_tick_in_the_calibrated_range(
    tmp_path: Path,
) -> None:
    config_path = _write(tmp_path)
    record = tmp_path / "pulses.csv"
    process = _firmware(config_path, "--mock", "--duration", "3", "--record", str(record))
    assert process.wait(timeout=SAFETY_TIMEOUT_S) == 0
    rows = _records(record)
    stop = next(e for e in _log(tmp_path) if e["event"] == "stop")
    assert stop["reason"] == "duration"
    assert stop["ticks"] + stop["skipped"] >= GRID_TICKS_3_S  # the whole 3 s at 50 Hz
    assert len({t for t, _, p in rows if p != 0}) == stop["ticks"]  # each tick commanded
    config = load_config(config_path)
    for calibration in config.hardware.calibrations:
        train = [(t, p) for t, c, p in rows if c == calibration.channel]
        on = [p for _, p in train if p != 0]
        low, high = calibration.safe_pulse_range_us
        assert all(low - 0.5 <= p <= high + 0.5 for p in on)
        assert train[-1][1] == 0  # relaxed at the end
        assert len(set(on)) > 5  # the policy moves the servo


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
    assert process.wait(timeout=SAFETY_TIMEOUT_S) == 0
    events = _log(tmp_path)
    kinds = [(e["event"], e.get("sensor")) for e in events]
    assert ("sensor_stale", "light") in kinds and ("sensor_fresh", "light") in kinds
    stale = next(e["t"] for e in events if e["event"] == "sensor_stale")
    fresh = next(e["t"] for e in events if e["event"] == "sensor_fresh")
    assert 1.0 <= stale < fresh and fresh >= 2.0  # the faults' times are on the tick grid
    stop = next(e for e in events if e["event"] == "stop")
    assert stop["ticks"] + stop["skipped"] >= GRID_TICKS_3_S  # the loop ran the whole 3 s
    assert len({t for t, _, p in _records(record) if p != 0}) == stop["ticks"]
    assert stop["servo_write_failures"] > 0


def test_sigterm_relaxes_the_servos(tmp_path: Path) -> None:
    config_path = _write(tmp_path)
    record = tmp_path / "pulses.csv"
    process = _firmware(config_path, "--mock", "--record", str(record))
    wait_until(
        lambda: _heartbeat_running(tmp_path), "the firmware's first ticks"
    )  # the loop is ticking
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=SAFETY_TIMEOUT_S) == 0
    rows = _records(record)
    for channel in (0, 1, 5):
        assert [p for _, c, p in rows if c == channel][-1] == 0
    stop = next(e for e in _log(tmp_path) if e["event"] == "stop")
    assert stop["reason"] == "SIGTERM"


def test_kill_9_and_restart_resumes_learning_from_the_checkpoint(tmp_path: Path) -> None:
    key = generate_key_file(tmp_path / "robot.key")  # the tracker answers only its signatures
    with FakeTracker(key=key) as tracker:
        config_path = _write(tmp_path, url=tracker.url, evaluation=0.4)
        checkpoint = tmp_path / "checkpoint.json"
        first = _firmware(config_path, "--mock", "--no-watchdog")

        def evaluations() -> int:
            try:
                return int(json.loads(checkpoint.read_text())["evaluations"])
            except (OSError, ValueError):
                return 0

        wait_until(lambda: evaluations() >= 3, "three checkpointed evaluations")
        first.send_signal(signal.SIGKILL)
        first.wait(timeout=SAFETY_TIMEOUT_S)
        saved = json.loads(checkpoint.read_text())
        done = saved["evaluations"]
        log_lines = len(_log(tmp_path))

        def told_after_restart() -> int:
            return sum(e["event"] == "evaluation" for e in _log(tmp_path)[log_lines:])

        second = _firmware(config_path, "--mock", "--no-watchdog")
        wait_until(lambda: told_after_restart() >= 2, "two evaluations after the restart")
        second.send_signal(signal.SIGTERM)
        assert second.wait(timeout=SAFETY_TIMEOUT_S) == 0
    events = _log(tmp_path)[log_lines:]
    start = next(e for e in events if e["event"] == "start")
    assert start["resumed_evaluations"] == done
    first_window = next(e for e in events if e["event"] == "window_start")
    assert first_window["index"] == done
    told = [e for e in events if e["event"] == "evaluation"]
    assert [e["index"] for e in told] == list(range(done, done + len(told)))
    # The resumed learner is exactly the checkpointed one, told the logged fitnesses.
    learner = RLPower.from_state(saved["learner"])
    for evaluation in told:
        learner.tell(evaluation["fitness"])
    final = json.loads(checkpoint.read_text())
    assert final["evaluations"] == done + len(told)
    assert final["learner"] == json.loads(json.dumps(learner.state()))
    assert all(signer == "5" for _, _, signer in tracker.requests)  # every one signed


PIGPIO_GPIOS = {17, 27, 22}  # the pigpio backend's channels in CONFIG


@contextlib.contextmanager
def mock_pigpiod(tmp_path: Path) -> Iterator[tuple[str, Path]]:
    """A mock pigpiod daemon on a free port: ("127.0.0.1:PORT", its pulse log)."""
    port_file, pulses = tmp_path / "port", tmp_path / "pigpiod.csv"
    daemon = subprocess.Popen(
        [
            *(sys.executable, "-m", "firmware.hal.mock.pigpiod", "--port", "0"),
            *("--port-file", str(port_file), "--log", str(pulses)),
        ],
        cwd=ROOT,
        stderr=subprocess.DEVNULL,
    )
    try:
        wait_until(port_file.exists, "mock pigpiod's port")
        yield f"127.0.0.1:{port_file.read_text().strip()}", pulses
    finally:
        daemon.terminate()
        daemon.wait(timeout=SAFETY_TIMEOUT_S)


def pulse_rows(pulses: Path) -> list[tuple[int, int]]:
    """(gpio, pulse width) of every change the mock pigpiod logged, in order."""
    lines = _text(pulses).splitlines()[1:]
    return [(int(g), int(p)) for _, g, p in (line.split(",") for line in lines)]


def last_pulses(pulses: Path) -> dict[int, int]:
    return {g: p for g, p in pulse_rows(pulses)}


def test_kill_9_makes_the_watchdog_relax_pigpio_servos(tmp_path: Path) -> None:
    with mock_pigpiod(tmp_path) as (address, pulses):
        config_path = _write(tmp_path, backend="pigpio")
        firmware = _firmware(config_path, "--mock", "--pigpiod", address)
        wait_until(
            lambda: "watchdog_armed" in _text(tmp_path / "watchdog.log"), "the watchdog to arm"
        )

        def all_pulsing() -> bool:
            return {g for g, p in pulse_rows(pulses) if p} == PIGPIO_GPIOS

        wait_until(all_pulsing, "every servo driven")  # every servo driven (after the ramped start)
        firmware.send_signal(signal.SIGKILL)
        firmware.wait(timeout=SAFETY_TIMEOUT_S)
        wait_until(
            lambda: "watchdog_relaxed" in _text(tmp_path / "watchdog.log"),
            "the watchdog to relax the servos",
        )
        rows = pulse_rows(pulses)
        for gpio in PIGPIO_GPIOS:
            train = [p for g, p in rows if g == gpio]
            assert train[-1] == 0, f"GPIO {gpio} still driven after kill -9"
    watchdog = [json.loads(line) for line in _text(tmp_path / "watchdog.log").splitlines()]
    relaxed = [e for e in watchdog if e["event"] == "watchdog_relaxed"]
    assert relaxed and relaxed[0]["reason"] == "firmware process died"
    wait_until(lambda: "watchdog_stop" in _text(tmp_path / "watchdog.log"), "the watchdog to exit")


def _text(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""
