"""The firmware drives servos only while its watchdog answers; it relaxes and exits when the
watchdog dies, stops or hangs (before, a dead watchdog went unnoticed and a kill -9 of the
firmware then left the servos pulsing)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

from firmware.hal.mock.clock import ManualClock
from firmware.runtime.heartbeat import (
    FORMAT,
    RUNNING,
    HeartbeatWriter,
    WatchdogMonitor,
    read_beat,
    watchdog_beat_path,
)
from tests.firmware.test_firmware_hil import (
    PIGPIO_GPIOS,
    ROOT,
    _firmware,
    _text,
    _write,
    last_pulses,
    mock_pigpiod,
    pulse_rows,
)
from tests.waiting import SAFETY_TIMEOUT_S, wait_until


def _ticks(heartbeat: Path) -> int:
    beat = read_beat(heartbeat)
    return 0 if beat is None else beat.counter


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_the_monitor_answers_only_while_the_counter_moves(tmp_path: Path) -> None:
    clock = ManualClock()
    path = tmp_path / "hb.watchdog"
    monitor = WatchdogMonitor(path, timeout_s=2.0, start_grace_s=30.0, clock=clock)
    assert monitor.check().answering is False and monitor.check().lost is None  # no file yet
    writer = HeartbeatWriter(path)
    writer.beat()
    assert monitor.check().answering is False  # seen once: it must move first
    writer.beat()
    assert monitor.check().answering is True
    clock.advance(1.9)
    assert monitor.check().answering is True
    clock.advance(0.2)
    lost = monitor.check()
    assert not lost.answering and "not answered for 2.10 s" in (lost.lost or "")
    writer.beat()
    assert monitor.check().answering is True
    writer.stopped()
    assert "stopped" in (monitor.check().lost or "")


def test_a_file_left_by_a_dead_watchdog_is_not_an_answer(tmp_path: Path) -> None:
    clock = ManualClock()
    path = tmp_path / "hb.watchdog"
    path.write_bytes(FORMAT.pack(_dead_pid(), 500, RUNNING))
    monitor = WatchdogMonitor(path, timeout_s=2.0, start_grace_s=30.0, clock=clock)
    assert monitor.check() == monitor.check()
    assert monitor.check().lost is None  # still within the start grace
    clock.advance(31.0)
    assert "no watchdog answered" in (monitor.check().lost or "")


def test_a_watchdog_that_dies_is_seen_at_once(tmp_path: Path) -> None:
    clock = ManualClock()
    path = tmp_path / "hb.watchdog"
    monitor = WatchdogMonitor(path, timeout_s=2.0, start_grace_s=30.0, clock=clock)
    path.write_bytes(FORMAT.pack(os.getpid(), 1, RUNNING))
    monitor.check()
    path.write_bytes(FORMAT.pack(os.getpid(), 2, RUNNING))
    assert monitor.check().answering
    path.write_bytes(FORMAT.pack(_dead_pid(), 2, RUNNING))
    assert "died" in (monitor.check().lost or "")


def test_servos_wait_for_the_watchdog_and_relax_when_it_is_killed(tmp_path: Path) -> None:
    with mock_pigpiod(tmp_path) as (address, pulses):
        config_path = _write(tmp_path, backend="pigpio")
        heartbeat = tmp_path / "heartbeat"
        firmware = _firmware(config_path, "--mock", "--pigpiod", address, "--no-watchdog")
        try:
            # No watchdog: the loop ticks, the servos stay off.
            wait_until(lambda: _ticks(heartbeat) > 100, "100 firmware ticks")
            assert all(p == 0 for _, p in pulse_rows(pulses))
            watchdog = subprocess.Popen(
                [sys.executable, "-m", "firmware", "watchdog", "--config", str(config_path)],
                cwd=ROOT,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )

            def all_pulsing() -> bool:
                return {g for g, p in pulse_rows(pulses) if p} == PIGPIO_GPIOS

            wait_until(all_pulsing, "the servos driven once the watchdog answers")
            watchdog.send_signal(signal.SIGKILL)
            watchdog.wait(timeout=SAFETY_TIMEOUT_S)
            assert firmware.wait(timeout=SAFETY_TIMEOUT_S) == 1
        finally:
            if firmware.poll() is None:
                firmware.kill()
        assert set(last_pulses(pulses).values()) == {0}  # relaxed by the firmware itself
    events = [json.loads(line) for line in _text(tmp_path / "firmware.log").splitlines()]
    lost = [e for e in events if e["event"] == "watchdog_lost"]
    assert len(lost) == 1 and "died" in lost[0]["reason"]
    assert events[-1]["event"] == "stop" and events[-1]["reason"] == "watchdog lost"
    assert watchdog_beat_path(heartbeat).exists()
