"""`firmware run`: the core on the hardware at 50 Hz, the tracking worker, checkpoints, watchdog.

Per tick (in the real-time loop): read the sensors, hand any finished window measurement to
the core (which tells the learner and switches policy), tick the core, command the servos,
show the LED, beat the heartbeat. Network requests and checkpoint writes happen on worker
threads of their own (firmware.runtime.background), so a slow arena or SD card never stalls a
tick and a hanging arena never holds a checkpoint back. SIGTERM/SIGINT end the loop at the
next tick; the servos are then relaxed on every way out (a Python error included), pending
checkpoints are written and the network gets NETWORK_STOP_WAIT_S, well inside the unit's
TimeoutStopSec (10 s).
"""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import IO

from firmware.config import RobotConfig
from firmware.credentials import RobotKey, load_key_if_present
from firmware.mating.agent import MatingAgent, load_own_genome
from firmware.mating.credentials import fetched_credentials
from firmware.runtime.background import TrackingWorker
from firmware.runtime.checkpoint import load_checkpoint
from firmware.runtime.core import RobotCore
from firmware.runtime.hardware import RobotHardware, open_hardware
from firmware.runtime.heartbeat import HeartbeatWriter, WatchdogMonitor, watchdog_beat_path
from firmware.runtime.learners import make_learner
from firmware.runtime.logs import log_event
from firmware.runtime.loop import RobotLoop
from firmware.runtime.pi_ports import AgentMating, LoggedEvents, WorkerTracking
from firmware.runtime.runner import RealTimeRunner
from firmware.tracking import TrackingClient

# The firmware drives servos only while its watchdog's own heartbeat moves: it polls every
# 20 ms (at real-time priority on the Pi), so 2 s of silence is a hung watchdog, not a busy
# machine; a dead one is seen at once (its pid). It may take 30 s to start on a Pi Zero.
WATCHDOG_ANSWER_TIMEOUT_S = 2.0
WATCHDOG_START_GRACE_S = 30.0

# What a request in flight gets at shutdown: with the servo ramp-down and the watchdog's 2 s
# this stays inside tol-firmware.service's TimeoutStopSec (10 s).
NETWORK_STOP_WAIT_S = 2.0


@dataclass(frozen=True)
class BusFault:
    """A fault injected into the mock I2C bus: `stuck` (OSError 110) or `nack` (121, random)."""

    kind: str
    start_s: float
    end_s: float
    probability: float = 1.0

    @classmethod
    def parse(cls, spec: str) -> BusFault:
        """`stuck:START:END` or `nack:PROBABILITY:START:END` (seconds since start)."""
        parts = spec.split(":")
        try:
            if parts[0] == "stuck" and len(parts) == 3:
                return cls("stuck", float(parts[1]), float(parts[2]))
            if parts[0] == "nack" and len(parts) == 4:
                return cls("nack", float(parts[2]), float(parts[3]), float(parts[1]))
        except ValueError:
            pass
        raise ValueError(
            f"--mock-fault {spec!r}: expected stuck:START:END or nack:PROBABILITY:START:END"
        )


@dataclass
class RunOptions:
    """How `firmware run` was asked to run."""

    mock: bool = False
    pigpiod: tuple[str, int] | None = None
    duration_s: float | None = None
    record: Path | None = None
    faults: Sequence[BusFault] = ()
    watchdog: bool = True
    config_path: Path | None = None


def start_watchdog(config_path: Path, options: RunOptions) -> subprocess.Popen[bytes]:
    """The separate watchdog process (survives our kill -9; relaxes through its own bus)."""
    command = [sys.executable, "-m", "firmware", "watchdog", "--config", str(config_path)]
    command += ["--exit-with", str(os.getpid())]
    if options.pigpiod is not None:
        command += ["--pigpiod", f"{options.pigpiod[0]}:{options.pigpiod[1]}"]
    return subprocess.Popen(command, start_new_session=True)


def tracking_client(config: RobotConfig, key: RobotKey | None) -> TrackingClient:
    """A client of the robot's arena that signs with its key."""
    return TrackingClient(
        config.tracking.url,
        config.marker_id,
        key,
        config.tracking.timeout_s,
        config.tracking.retries,
        towards_light=config.fitness.towards_light > 0.0,
    )


def open_mating(
    config: RobotConfig, logger: logging.Logger, key: RobotKey | None
) -> MatingAgent | None:
    """The mating agent, or None (logged) when the robot has no genome, no key pair, no
    arena public key to check its peers with, or no socket."""
    reason = None
    if config.mating.genome is None:
        reason = "no mating.genome in the config"
    elif key is None:
        reason = f"no robot key ({config.paths.key}: make one with `tol-firmware keygen`)"
    elif not config.arena_public_key:
        reason = "no arena_public_key (peers' certificates are checked with it)"
    if reason is None and key is not None:
        try:
            genome = load_own_genome(config)
            if genome is not None:
                client = tracking_client(config, key)
                credentials = fetched_credentials(client, key, config.arena_public_key)
                return MatingAgent(config, genome, logger, credentials)
        except (ValueError, OSError) as error:
            reason = str(error)
    log_event(logger, "mating_disabled", logging.WARNING, reason=reason)
    return None


class FirmwareRun:
    """One `firmware run`: set up, loop, and always relax on the way out."""

    def __init__(self, config: RobotConfig, options: RunOptions, logger: logging.Logger) -> None:
        self.config = config
        self.options = options
        self.logger = logger
        self.stop_reason = "duration"
        self.watchdog_lost: str | None = None
        self._watchdog_answered = False

    def _apply_faults(self, hardware: RobotHardware, t: float) -> None:
        if hardware.mock is None:
            return
        bus = hardware.mock.smbus
        stuck = any(f.kind == "stuck" and f.start_s <= t < f.end_s for f in self.options.faults)
        nack = max(
            (
                f.probability
                for f in self.options.faults
                if f.kind == "nack" and f.start_s <= t < f.end_s
            ),
            default=0.0,
        )
        if stuck != bus.stuck:
            (bus.stick if stuck else bus.unstick)()
            log_event(self.logger, "mock_fault", fault="stuck", active=stuck, t=round(t, 3))
        bus.nack_with_probability(nack)

    def run(self) -> int:
        """Run until the duration is over or a signal arrives; the exit status."""
        config, options, logger = self.config, self.options, self.logger
        resumed = load_checkpoint(config.paths.checkpoint, config.name, config.hinge_count)
        learner = make_learner(config, None if resumed is None else resumed.learner)
        core = RobotCore(config, learner, resumed)
        log_event(
            logger,
            "start",
            robot=config.name,
            marker=config.marker_id,
            hinges=config.hinge_count,
            backend=config.hardware.servo_backend,
            mock=options.mock,
            learner=config.learner.algorithm,
            resumed_evaluations=None if resumed is None else resumed.evaluations,
        )
        key = load_key_if_present(config.paths.key)
        if key is None:
            log_event(logger, "unsigned", logging.WARNING, reason=f"no key file {config.paths.key}")
        client = None if learner is None else tracking_client(config, key)
        record: IO[str] | None = None
        if options.record is not None:
            options.record.parent.mkdir(parents=True, exist_ok=True)
            record = options.record.open("w", encoding="utf-8", buffering=1 << 16)
        hardware = open_hardware(config, options.mock, options.pigpiod, record)
        worker = TrackingWorker(
            client,
            config.paths.checkpoint,
            logger,
            want_arena=core.navigator is not None,
        )
        heartbeat = HeartbeatWriter(config.paths.heartbeat)
        watchdog = None
        if options.watchdog and options.config_path is not None:
            if options.mock and options.pigpiod is None:
                log_event(logger, "watchdog_skipped", reason="in-process mock buses")
            else:
                watchdog = start_watchdog(options.config_path, options)
        supervision = None
        if not (options.mock and options.pigpiod is None):  # real servos need their watchdog
            supervision = WatchdogMonitor(
                watchdog_beat_path(config.paths.heartbeat),
                WATCHDOG_ANSWER_TIMEOUT_S,
                WATCHDOG_START_GRACE_S,
                time.monotonic,
            )
        agent = open_mating(config, logger, key)
        runner = RealTimeRunner(1.0 / config.tick_rate_hz)
        previous = {
            signum: signal.signal(signum, self._on_signal(runner))
            for signum in (signal.SIGTERM, signal.SIGINT)
        }
        period = 1.0 / config.tick_rate_hz
        health = {"imu": False, "light": False}
        loop = RobotLoop(
            core,
            WorkerTracking(worker),
            LoggedEvents(logger, worker),
            None if agent is None else AgentMating(agent, learner, logger),
        )
        status = 0
        try:

            def step(t: float, late: float) -> None:
                if late > config.watchdog_timeout_s and not hardware.servos.relaxed:
                    hardware.relax()  # the watchdog relaxed them too: ramp up again
                    log_event(logger, "stall", logging.WARNING, late_s=round(late, 4))
                self._apply_faults(hardware, t)
                sensors = hardware.read_sensors()
                self._log_staleness(hardware, health, t)
                out = loop.step(t, sensors)
                supervised = supervision is None or self._supervised(supervision, hardware, runner)
                if supervised:
                    hardware.servos.command(out.targets_rad, period)
                hardware.show(out.led)
                heartbeat.beat()

            stats = runner.run(step, options.duration_s)
        except Exception as error:
            status = 1
            log_event(logger, "crash", logging.ERROR, error=repr(error))
            stats = runner.stats()
            logger.exception("traceback")
        finally:
            if agent is not None:
                agent.close()
            hardware.close()
            heartbeat.stopped()
            heartbeat.close()
            for signum, handler in previous.items():
                signal.signal(signum, handler)
        worker.stop(NETWORK_STOP_WAIT_S)
        if self.watchdog_lost is not None:
            status = 1
        if record is not None:
            record.close()
        if watchdog is not None:
            try:
                watchdog.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                watchdog.terminate()
        backend = hardware.servos.backend
        write_failures = getattr(getattr(backend, "inner", backend), "write_failures", None)
        log_event(
            logger,
            "stop",
            reason=self.stop_reason,
            evaluations=core.evaluations,
            invalid_evaluations=core.invalid_evaluations,
            servo_write_failures=write_failures,
            **stats.to_json(),
        )
        return status

    def _log_staleness(self, hardware: RobotHardware, health: dict[str, bool], t: float) -> None:
        """Log a sensor going stale or fresh again."""
        for name, stale in (
            ("imu", hardware.health.imu_stale),
            ("light", hardware.health.light_stale),
        ):
            if stale != health[name]:
                health[name] = stale
                log_event(
                    self.logger,
                    "sensor_stale" if stale else "sensor_fresh",
                    logging.WARNING if stale else logging.INFO,
                    sensor=name,
                    t=round(t, 3),
                )

    def _supervised(
        self, supervision: WatchdogMonitor, hardware: RobotHardware, runner: RealTimeRunner
    ) -> bool:
        """Whether the servos may be driven this tick; a lost watchdog relaxes them and ends
        the run (exit status 1, so systemd restarts the firmware with its watchdog)."""
        state = supervision.check()
        if state.answering:
            if not self._watchdog_answered:
                self._watchdog_answered = True
                log_event(self.logger, "watchdog_answering", path=str(supervision.path))
            return True
        if state.lost is not None and not runner.stop_event.is_set():
            hardware.relax()
            self.stop_reason = "watchdog lost"
            self.watchdog_lost = state.lost
            log_event(self.logger, "watchdog_lost", logging.ERROR, reason=state.lost)
            runner.stop_event.set()
        return False

    def _on_signal(self, runner: RealTimeRunner) -> Callable[[int, FrameType | None], None]:
        def handler(signum: int, frame: FrameType | None) -> None:
            self.stop_reason = signal.Signals(signum).name
            runner.stop_event.set()

        return handler
