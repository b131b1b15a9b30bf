"""The heartbeat between the firmware and its watchdog: a small file updated every tick.

24 bytes, three little-endian int64: the firmware's pid, a tick counter and a state
(0 starting, 1 running, 2 stopped cleanly). Written with pwrite (no fsync: it lives in /run,
a tmpfs), so a beat costs a few microseconds and survives the writer's death unchanged.
"""

from __future__ import annotations

import os
import struct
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
