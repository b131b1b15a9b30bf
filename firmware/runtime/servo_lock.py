"""One driver of the servos at a time: an exclusive flock on `servos.lock` beside the heartbeat.

`run` (the service too) holds it while it runs; `selftest` and `calibrate` take it before they
touch a chip and refuse, naming the holder and how to stop it, while it is held. The kernel
drops the lock when its holder exits or dies (kill -9 included), so a stale file never blocks.
The watchdog does not take it: it only relaxes servos after `run` is gone.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
from types import TracebackType

from firmware.config import RobotConfig
from firmware.hal.buses import HalError

LOCK_NAME = "servos.lock"
STOP_SERVICE = "sudo systemctl stop tol-firmware"


class ServosBusyError(HalError):
    """Another process drives the servos now (the service, or a `run` by hand)."""


def servo_lock_path(config: RobotConfig) -> Path:
    """The robot's lock file: next to its heartbeat (/run/tol-firmware/servos.lock)."""
    return config.paths.heartbeat.with_name(LOCK_NAME)


def _holder(path: Path) -> str:
    try:
        pid, _, command = path.read_text(encoding="utf-8").strip().partition(" ")
    except (OSError, UnicodeDecodeError):
        return "another tol-firmware process"
    return f"tol-firmware {command or 'run'} (pid {pid})" if pid.isdigit() else "another process"


class ServoLock:
    """The held lock; release it (or leave the `with` block) when the servos are relaxed."""

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        self._fd: int | None = fd

    @classmethod
    def take(cls, path: Path, command: str) -> ServoLock:
        """Take the lock for `command` (run, selftest, calibrate) or raise ServosBusyError."""
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            try:
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except PermissionError:  # another user's lock file: flock works read-only too
                fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
        except OSError as error:
            raise HalError(
                f"cannot open the servo lock {path}: {error.strerror or error} "
                "(run as the firmware's user, or with sudo)"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ServosBusyError(
                f"the servos are driven by {_holder(path)} (lock {path}): stop it first "
                f"(`{STOP_SERVICE}` for the service, Ctrl-C for a `run` by hand), "
                f"then {command} again"
            ) from None
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()} {command}\n".encode(), 0)
        except OSError:
            pass  # a read-only lock file: the lock holds, the holder is just not named
        return cls(path, fd)

    def release(self) -> None:
        """Let another command drive the servos (the file stays: removing it would race)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> ServoLock:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.release()
