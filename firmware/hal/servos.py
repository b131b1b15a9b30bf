"""A bank of hinge servos: slew-limited, ramped at start, relaxable, over pigpio or a PCA9685.

The runtime calls `ServoBank.command(targets, dt)` once per tick. Every servo moves toward
its target by at most `max_speed_rad_s * dt`; after a start (or a relax) the servos are
switched on one after another and their speed limit rises from zero over `ramp_time_s`,
because all servos lurching at once draw enough current to brown out a Raspberry Pi.
Every pulse passes through the servo's calibration, which clamps it to the safe range.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable, Sequence
from functools import partial
from types import FrameType
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from firmware.hal.buses import PigpioLike
from firmware.hal.i2c_retry import DEFAULT_RETRY, RetryPolicy, retry_after_failure
from firmware.hal.pca9685 import BLOCK_MAX_CHANNELS, PCA9685, channel_register
from firmware.hal.pca9685 import CHANNELS as PCA9685_CHANNELS
from firmware.hal.pins import SERVO_GPIOS_2016
from firmware.hal.servo_calibration import (
    SERVO_FREQUENCY_HZ,
    CalibrationTable,
    ServoCalibration,
)
from genome.parts import MG90S

DEFAULT_RAMP_TIME_S = 2.0
_FLOAT64 = np.dtype(np.float64)  # the dtype object of native float64 arrays
DEFAULT_ENABLE_INTERVAL_S = 0.1


class ServoBackend(Protocol):
    """Something that sends servo pulses on numbered channels."""

    @property
    def channel_count(self) -> int:
        """Number of channels (valid channels are 0..channel_count-1)."""
        ...

    def set_pulse_us(self, channel: int, pulse_us: int) -> None:
        """Send pulses of `pulse_us` microseconds on a channel."""
        ...

    def set_off(self, channel: int) -> None:
        """Stop a channel's pulses (the servo goes limp)."""
        ...

    def set_pulses_us(self, channels: Sequence[int], pulses_us: Sequence[int]) -> None:
        """`set_pulse_us` for several channels at once (what ServoBank calls each tick)."""
        ...


class PigpioServos:
    """Servo pulses from pigpio (50 Hz, any GPIO); channel n is `gpios[n]`."""

    def __init__(self, pi: PigpioLike, gpios: Sequence[int] = SERVO_GPIOS_2016) -> None:
        if len(set(gpios)) != len(gpios):
            raise ValueError(f"PigpioServos: GPIOs used twice in {list(gpios)}")
        self.pi = pi
        self.gpios = tuple(gpios)

    @property
    def channel_count(self) -> int:
        """Number of servo GPIOs."""
        return len(self.gpios)

    def set_pulse_us(self, channel: int, pulse_us: int) -> None:
        """Send pulses of `pulse_us` on the channel's GPIO."""
        self.pi.set_servo_pulsewidth(self.gpios[channel], pulse_us)

    def set_off(self, channel: int) -> None:
        """Stop the channel's pulses (pulse width 0)."""
        self.pi.set_servo_pulsewidth(self.gpios[channel], 0)

    def set_pulses_us(self, channels: Sequence[int], pulses_us: Sequence[int]) -> None:
        """Send each channel its pulse width (pigpio takes one GPIO per call)."""
        set_width, gpios = self.pi.set_servo_pulsewidth, self.gpios
        for channel, pulse in zip(channels, pulses_us, strict=True):
            set_width(gpios[channel], pulse)


_UNKNOWN = -1  # what PCA9685Servos knows of a channel: not written, or the write failed
_OFF = -2  # full off; otherwise the counts written


class PCA9685Servos:
    """Servo pulses from a PCA9685 (set up already); failed writes are retried, then skipped.

    A write that still fails leaves its channels on their previous pulses (the chip keeps
    sending them) and is counted in `write_failures`; the next command writes them again.
    Unchanged channels are not rewritten, which keeps the bus quiet while servos hold.
    `set_pulses_us` writes each run of consecutive changed channels in one auto-increment
    block write (at most 8 channels, the SMBus limit), so 16 moving servos cost 2
    transactions per tick instead of 16; the bytes landing in each register are the same.
    """

    def __init__(
        self,
        pca: PCA9685,
        policy: RetryPolicy = DEFAULT_RETRY,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.pca = pca
        self._policy = policy
        self._sleep = sleep
        self._sent = [_UNKNOWN] * PCA9685_CHANNELS  # per channel: counts, _OFF or _UNKNOWN
        self.write_failures = 0  # write transactions that failed after their retries

    @property
    def channel_count(self) -> int:
        """The chip's 16 channels."""
        return PCA9685_CHANNELS

    def set_pulse_us(self, channel: int, pulse_us: int) -> None:
        """Send pulses of `pulse_us` on a channel, unless it already sends them."""
        channel_register(channel)  # a clear error for a channel the chip lacks
        counts = self.pca.pulse_counts(pulse_us)
        if self._sent[channel] == counts:
            return
        self._write([channel], [counts], lambda: self.pca.set_pulse_us(channel, pulse_us))

    def set_off(self, channel: int) -> None:
        """Switch a channel fully off."""
        channel_register(channel)
        self._write([channel], [_OFF], lambda: self.pca.set_full_off(channel))

    def set_pulses_us(self, channels: Sequence[int], pulses_us: Sequence[int]) -> None:
        """Send several channels' pulses; changed channels go out in block writes."""
        if channels and not (min(channels) >= 0 and max(channels) < PCA9685_CHANNELS):
            raise ValueError(f"PCA9685 channels {list(channels)} are not all within 0..15")
        sent = self._sent
        counts = self.pca.pulse_counts_of(pulses_us)
        changed = [(ch, c) for ch, c in zip(channels, counts, strict=True) if sent[ch] != c]
        if not changed:
            return
        changed.sort()
        first, run = changed[0][0], [changed[0][1]]
        for channel, count in changed[1:]:
            if channel == first + len(run) and len(run) < BLOCK_MAX_CHANNELS:
                run.append(count)
                continue
            self._write_run(first, run)
            first, run = channel, [count]
        self._write_run(first, run)

    def _write_run(self, first: int, counts: list[int]) -> None:
        """One block write of consecutive channels from `first`; a failure marks them unknown."""
        try:
            self.pca.set_channels(first, counts)
        except OSError as error:
            write = partial(self.pca.set_channels, first, counts)
            try:
                retry_after_failure(error, write, self._policy, self._sleep)
            except OSError:
                self.write_failures += 1
                self._sent[first : first + len(counts)] = [_UNKNOWN] * len(counts)
                return
        self._sent[first : first + len(counts)] = counts

    def _write(self, channels: list[int], counts: list[int], write: Callable[[], None]) -> None:
        try:
            try:
                write()
            except OSError as error:
                retry_after_failure(error, write, self._policy, self._sleep)
        except OSError:
            self.write_failures += 1
            for channel in channels:
                self._sent[channel] = _UNKNOWN
            return
        for channel, count in zip(channels, counts, strict=True):
            self._sent[channel] = count


class ServoBank:
    """The robot's hinge servos, in hinge order: targets in radians, pulses out."""

    def __init__(
        self,
        backend: ServoBackend,
        calibrations: Sequence[ServoCalibration],
        max_speed_rad_s: float = MG90S.speed_rad_s,
        ramp_time_s: float = DEFAULT_RAMP_TIME_S,
        enable_interval_s: float = DEFAULT_ENABLE_INTERVAL_S,
        start_angles: ArrayLike | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        channels = [c.channel for c in calibrations]
        if len(set(channels)) != len(channels):
            raise ValueError(f"ServoBank: servo channels used twice in {channels}")
        for channel in channels:
            if channel >= backend.channel_count:
                raise ValueError(
                    f"ServoBank: servo channel {channel} does not exist "
                    f"(the backend has {backend.channel_count})"
                )
        for name, value in (
            ("max_speed_rad_s", max_speed_rad_s),
            ("ramp_time_s", ramp_time_s),
            ("enable_interval_s", enable_interval_s),
        ):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"ServoBank: {name} must be >= 0, got {value}")
        if max_speed_rad_s == 0.0:
            raise ValueError("ServoBank: max_speed_rad_s must be > 0")
        self.backend = backend
        self.calibrations = tuple(calibrations)
        self.max_speed_rad_s = max_speed_rad_s
        self.ramp_time_s = ramp_time_s
        self.enable_interval_s = enable_interval_s
        self._sleep = sleep
        self._table = CalibrationTable(self.calibrations)
        self._low, self._high = self._table.angle_low, self._table.angle_high
        self._limits = np.stack([self._low, self._high], axis=1)
        self._channels = self._table.channels.tolist()
        start = np.zeros(len(self.calibrations)) if start_angles is None else start_angles
        self._positions_list: list[float] = self._checked(start, "start_angles").tolist()
        self._low_list: list[float] = self._low.tolist()
        self._high_list: list[float] = self._high.tolist()
        self._relaxed = True
        self._ramped = False  # every servo enabled and at full speed since the last start
        self._since_start = 0.0

    @property
    def servo_count(self) -> int:
        """Number of servos (= hinges)."""
        return len(self.calibrations)

    @property
    def positions(self) -> NDArray[np.float64]:
        """Where each servo was last sent (rad), or is assumed to be while relaxed."""
        return np.array(self._positions_list)

    @property
    def relaxed(self) -> bool:
        """Whether the pulses are off (the next command starts a ramp)."""
        return self._relaxed

    def speed_limits(self) -> NDArray[np.float64]:
        """Each servo's current speed limit (rad/s): 0 until it is enabled, then ramping up."""
        return np.array(self._speed_limit_list())

    def _speed_limit_list(self) -> list[float]:
        since, interval = self._since_start, self.enable_interval_s
        ramp, top = self.ramp_time_s, self.max_speed_rad_s
        limits = []
        for i in range(self.servo_count):
            since_enable = since - interval * i
            if ramp == 0.0:
                fraction = 1.0 if since_enable >= 0.0 else 0.0
            else:
                fraction = since_enable / ramp
                fraction = 0.0 if fraction < 0.0 else (1.0 if fraction > 1.0 else fraction)
            limits.append(top * fraction)
        return limits

    def command(self, targets_rad: ArrayLike, dt: float) -> NDArray[np.float64]:
        """Move every servo toward its target for one tick of `dt` seconds; new positions.

        Plain loops over the servos (at most 16): cheaper than numpy's per-call overhead,
        on the Pi as in the simulated twin, with the same float arithmetic.
        """
        wanted = self._checked_list(targets_rad, "targets")
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"ServoBank.command: dt must be > 0, got {dt}")
        if self._relaxed:
            self._relaxed = False
            self._ramped = False
            self._since_start = 0.0
        self._since_start += dt
        limits: list[float] | None = None
        if not self._ramped:
            ramp = self._speed_limit_list()
            # Time only grows, so once every limit is at full speed it stays there.
            self._ramped = all(limit == self.max_speed_rad_s for limit in ramp)
            if not self._ramped:
                limits = ramp
        if limits is None:
            bounds = [self.max_speed_rad_s * dt] * len(wanted)
        else:
            bounds = [limit * dt for limit in limits]
        positions = []
        # Conditional expressions are min(max(x, low), high) without two builtin calls.
        for target, low, high, position, bound in zip(
            wanted, self._low_list, self._high_list, self._positions_list, bounds, strict=True
        ):
            target = low if low > target else target
            step = (high if high < target else target) - position
            step = -bound if -bound > step else step
            positions.append(position + (bound if bound < step else step))
        self._positions_list = positions
        pulses = self._table.rounded_pulses_us(positions)
        if limits is None:
            self.backend.set_pulses_us(self._channels, pulses)
        else:
            enabled = [i for i, limit in enumerate(limits) if limit > 0.0]
            self.backend.set_pulses_us(
                [self._channels[i] for i in enabled], [pulses[i] for i in enabled]
            )
        return np.array(positions)

    def relax(self) -> None:
        """Switch every servo's pulses off; the next command ramps up again."""
        for calibration in self.calibrations:
            self.backend.set_off(calibration.channel)
        self._relaxed = True

    def park(
        self, angles_rad: ArrayLike | None = None, tick_s: float = 1 / SERVO_FREQUENCY_HZ
    ) -> int:
        """Move (slew-limited, ramped if relaxed) to a pose and hold it; returns ticks taken."""
        angles = np.zeros(self.servo_count) if angles_rad is None else angles_rad
        goal = np.clip(self._checked(angles, "park angles"), self._low, self._high)
        span = float(np.max(self._limits[:, 1] - self._limits[:, 0], initial=0.0))
        worst_s = (
            self.ramp_time_s
            + self.enable_interval_s * self.servo_count
            + span / self.max_speed_rad_s
        )
        for tick in range(1, math.ceil(worst_s / tick_s) + 2):
            self.command(goal, tick_s)
            self._sleep(tick_s)
            if np.allclose(self._positions_list, goal, rtol=0.0, atol=1e-9):
                return tick
        raise AssertionError("unreachable: the slew limit reaches any pose within worst_s")

    def _checked_list(self, values: ArrayLike, name: str) -> list[float]:
        """`_checked` as a list of floats (a float array of the right shape goes straight)."""
        if not (
            isinstance(values, np.ndarray)
            and values.dtype is _FLOAT64
            and values.shape == (self.servo_count,)
        ):
            values = self._checked(values, name)
        floats: list[float] = values.tolist()
        if not all(map(math.isfinite, floats)):
            raise ValueError(f"ServoBank: {name} contain non-finite values: {floats}")
        return floats

    def _checked(self, values: ArrayLike, name: str) -> NDArray[np.float64]:
        array = np.asarray(values, dtype=float)
        if array.shape != (self.servo_count,):
            raise ValueError(
                f"ServoBank: {name} must have {self.servo_count} values, got shape {array.shape}"
            )
        if not np.isfinite(array).all():
            raise ValueError(f"ServoBank: {name} contain non-finite values: {array.tolist()}")
        return array


class Relaxable(Protocol):
    """Anything that can switch its actuators off."""

    def relax(self) -> None:
        """Switch the actuators off."""
        ...


def relax_on_signals(
    target: Relaxable, signums: Sequence[int] = (signal.SIGTERM, signal.SIGINT)
) -> Callable[[], None]:
    """Make SIGTERM/SIGINT relax the servos first, then act as before; returns an undo."""
    previous = {signum: signal.getsignal(signum) for signum in signums}

    def handler(signum: int, frame: FrameType | None) -> None:
        target.relax()
        before = previous[signum]
        if before is signal.SIG_IGN:
            return
        if callable(before):
            before(signum, frame)
        elif signum == signal.SIGINT:
            raise KeyboardInterrupt
        else:
            raise SystemExit(128 + signum)

    for signum in signums:
        signal.signal(signum, handler)

    def restore() -> None:
        for signum, before in previous.items():
            signal.signal(signum, signal.SIG_DFL if before is None else before)

    return restore
