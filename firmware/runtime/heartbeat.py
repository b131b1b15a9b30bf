"""The heartbeat between the firmware and its watchdog: a small file updated every tick.

24 bytes, three little-endian int64: the firmware's pid, a tick counter and a state
(0 starting, 1 running, 2 stopped cleanly). The watchdog writes one of its own the same way
(`watchdog_beat_path`), so the firmware drives servos only while its watchdog answers.
Written with pwrite (no fsync: it lives in /run, a tmpfs), so a beat costs a few
microseconds and survives the writer's death unchanged.
"""

from __future__ import annotations

import os
import struct
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

FORMAT = struct.Struct("<qqq")
STARTING = 0
RUNNING = 1
STOPPED = 2


@dataclass(frozen=True)
class Beat:
    """One reading of the heartbeat file."""

    pid: int
    counter: int
    state: int


class HeartbeatWriter:
    """The firmware's side: `beat()` every tick, `stopped()` after relaxing on a clean exit."""

    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self._fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        self._pid = os.getpid()
        self._counter = 0
        os.pwrite(self._fd, FORMAT.pack(self._pid, 0, STARTING), 0)

    def beat(self) -> None:
        """One more tick done."""
        self._counter += 1
        os.pwrite(self._fd, FORMAT.pack(self._pid, self._counter, RUNNING), 0)

    def stopped(self) -> None:
        """The servos are relaxed and the firmware is exiting on purpose."""
        os.pwrite(self._fd, FORMAT.pack(self._pid, self._counter, STOPPED), 0)

    def close(self) -> None:
        """Close the file (its content stays)."""
        os.close(self._fd)


def read_beat(path: Path) -> Beat | None:
    """The heartbeat file's content, or None when it is missing or short."""
    try:
        with path.open("rb") as handle:
            data = handle.read(FORMAT.size)
    except OSError:
        return None
    if len(data) < FORMAT.size:
        return None
    return Beat(*FORMAT.unpack(data))


def pid_alive(pid: int) -> bool:
    """Whether a process with this pid exists (and is not a zombie we can see)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        status = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except (OSError, IndexError):
        return True
    return status != "Z"


def watchdog_beat_path(heartbeat: Path) -> Path:
    """Where the watchdog writes its own heartbeat (next to the firmware's)."""
    return heartbeat.with_name(heartbeat.name + ".watchdog")


@dataclass(frozen=True)
class Supervision:
    """What the firmware knows of its watchdog: `answering`, else `lost` says why (None while
    it may still be starting)."""

    answering: bool
    lost: str | None = None


class WatchdogMonitor:
    """The firmware's side of the watchdog's heartbeat (read every tick: one 24-byte read).

    Answering: the watchdog's counter has moved since the firmware first read it (a file left
    by an earlier watchdog never does), its process lives and the counter moved within
    `timeout_s`. Lost, once it has answered: its process died (kill -9: seen at the next tick),
    it stopped on purpose, or it has not moved for `timeout_s`; or it never answered within
    `start_grace_s`.
    """

    def __init__(
        self, path: Path, timeout_s: float, start_grace_s: float, clock: Callable[[], float]
    ) -> None:
        self.path = path
        self.timeout_s = timeout_s
        self._clock = clock
        self._deadline = clock() + start_grace_s
        self._last: tuple[int, int] | None = None
        self._moved_at = 0.0
        self.answered = False

    def check(self) -> Supervision:
        now = self._clock()
        beat = read_beat(self.path)
        if beat is None or beat.state != RUNNING or not pid_alive(beat.pid):
            if self.answered:
                what = "stopped" if beat is not None and beat.state == STOPPED else "died"
                return Supervision(False, f"the watchdog ({self.path}) {what}")
            return self._waiting(now)
        key = (beat.pid, beat.counter)
        if key != self._last:
            first = self._last is None
            self._last, self._moved_at = key, now
            self.answered = self.answered or not first
        if not self.answered:
            return self._waiting(now)
        if now - self._moved_at > self.timeout_s:
            silent = now - self._moved_at
            return Supervision(False, f"the watchdog has not answered for {silent:.2f} s")
        return Supervision(True)

    def _waiting(self, now: float) -> Supervision:
        if now > self._deadline:
            return Supervision(False, f"no watchdog answered in {self.path} (is it running?)")
        return Supervision(False)
