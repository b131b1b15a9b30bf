"""The watchdog process: relaxes the servos through its own bus connection when ticks stop.

pigpiod and the PCA9685 both keep sending the last pulses after the firmware dies, so a
signal handler inside the firmware is not enough. This process watches the heartbeat file;
when the firmware's counter stops moving for longer than `watchdog_timeout_s` (a stall), or
its process is gone (kill -9, crash, power-management kill), it switches every servo off via
a fresh connection to pigpiod or to the PCA9685, retrying until that succeeds. It beats a
heartbeat of its own every poll, and the firmware relaxes and exits when that stops.
"""

from __future__ import annotations

import logging
import signal
import time
from collections.abc import Callable
from types import FrameType

from firmware.config import RobotConfig
from firmware.hal.buses import HalError
from firmware.runtime.hardware import relax_directly
from firmware.runtime.heartbeat import (
    RUNNING,
    STOPPED,
    HeartbeatWriter,
    pid_alive,
    read_beat,
    watchdog_beat_path,
)
from firmware.runtime.logs import log_event

POLL_S = 0.02


class Watchdog:
    """Heartbeat watcher; `poll()` once per POLL_S, `run()` until told to exit."""

    def __init__(
        self,
        config: RobotConfig,
        logger: logging.Logger,
        pigpiod: tuple[str, int] | None = None,
        exit_with: int | None = None,
        relax: Callable[[], str] | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.config = config
        self.logger = logger
        self.exit_with = exit_with
        self._relax = relax or (lambda: relax_directly(config, pigpiod))
        self._clock = clock
        self._last: tuple[int, int] | None = None
        self._changed_at = clock()
        self.armed = False
        self.relaxed = False
        self.done = False

    def _do_relax(self, reason: str, pid: int) -> None:
        try:
            via = self._relax()
        except (HalError, OSError, Exception) as error:
            log_event(self.logger, "watchdog_relax_failed", logging.ERROR, error=str(error))
            return
        self.relaxed = True
        log_event(self.logger, "watchdog_relaxed", logging.WARNING, reason=reason, pid=pid, via=via)

    def poll(self) -> None:
        """Check the heartbeat once and act."""
        now = self._clock()
        beat = read_beat(self.config.paths.heartbeat)
        if beat is not None and beat.state == RUNNING:
            key = (beat.pid, beat.counter)
            if key != self._last:
                if not self.armed:
                    log_event(self.logger, "watchdog_armed", pid=beat.pid)
                self._last, self._changed_at = key, now
                self.armed, self.relaxed = True, False
            elif self.armed and not self.relaxed:
                if not pid_alive(beat.pid):
                    self._do_relax("firmware process died", beat.pid)
                elif now - self._changed_at > self.config.watchdog_timeout_s:
                    self._do_relax(f"no tick for {now - self._changed_at:.3f} s", beat.pid)
        elif beat is not None and beat.state == STOPPED:
            self.armed = False
            if self.exit_with is not None and beat.pid == self.exit_with:
                self.done = True
        if self.exit_with is not None and not pid_alive(self.exit_with):
            if self.armed and not self.relaxed:
                self._do_relax("firmware process died", self.exit_with)
            if not self.armed or self.relaxed:
                self.done = True

    def run(self) -> int:
        """Poll until the watched firmware is gone (or forever as a service); exit status."""

        def on_term(signum: int, frame: FrameType | None) -> None:
            if self.armed and not self.relaxed:
                self._do_relax(f"watchdog got {signal.Signals(signum).name}", -1)
            self.done = True

        signal.signal(signal.SIGTERM, on_term)
        signal.signal(signal.SIGINT, on_term)
        log_event(
            self.logger,
            "watchdog_start",
            heartbeat=str(self.config.paths.heartbeat),
            timeout_s=self.config.watchdog_timeout_s,
            exit_with=self.exit_with,
        )
        answer = HeartbeatWriter(watchdog_beat_path(self.config.paths.heartbeat))
        try:
            while not self.done:
                self.poll()
                answer.beat()  # the firmware drives servos only while this moves
                time.sleep(POLL_S)
        finally:
            answer.stopped()
            answer.close()
        log_event(self.logger, "watchdog_stop")
        return 0
