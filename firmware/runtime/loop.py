"""The robot's per-tick sequence around RobotCore, over small ports the Pi and the twin plug.

One `RobotLoop.step(t, sensors)`:
  1. hand finished windows' measurements to the core (`core.complete`), tell `events`;
  2. `core.tick(t, sensors)` (`events.ticked`);
  3. a window that started -> `tracking.start`; one a mate wait cut off -> `events`;
  4. the mating step (`mating.step`), while the robot has a mating agent;
  5. a new life state -> `events.life_state`;
  6. a window that ended -> `tracking.end` (the Pi fetches its measurement on a worker
     thread; the twin's trail or loopback arena answers at once), then step 1 again, so a
     measurement that is ready now is completed in this same tick.
Driving the servos and the LED with the tick's output stays with the caller (the Pi's
supervised hardware, the twin's buses).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

from firmware.brains.base import SensorReadings
from firmware.navigation.arena_view import ArenaView
from firmware.runtime.core import Evaluation, RobotCore, TickOutput, WindowEnd
from firmware.tracking import WindowMeasurement


@dataclass(frozen=True)
class Measured:
    """A finished window and what the tracker measured (None, with the error, if nothing)."""

    window: WindowEnd
    measurement: WindowMeasurement | None
    error: str | None = None
    arena: ArenaView | None = None  # what a navigating robot asked the arena alongside


class WindowTracking(Protocol):
    """Where windows are measured: the arena over HTTP, or the twin's own trail."""

    def start(self, index: int, t: float) -> None:
        """Window `index` starts now: restart the tracker's window."""

    def end(self, window: WindowEnd, t: float) -> None:
        """The window is over: ask for its measurement (it comes back through `ready`)."""

    def ready(self) -> Iterable[Measured]:
        """The measurements that have come back since the last call."""


class MatingPort(Protocol):
    """The mating agent's share of a tick (handshake rounds by fertility, its reports)."""

    def step(self, core: RobotCore, t: float) -> None:
        """Hand the agent's reports to the life machine; start or cancel rounds."""


class LoopEvents(Protocol):
    """What a tick tells the outside: logs, the arena's dashboard, a run's records."""

    def ticked(self, out: TickOutput, t: float) -> None:
        """The core ticked (before the window's start is handed to tracking)."""

    def evaluated(self, measured: Measured, evaluation: Evaluation, core: RobotCore) -> None:
        """A window's measurement went to the learner."""

    def window_started(self, index: int, t: float) -> None:
        """A window started."""

    def window_abandoned(self, index: int, t: float) -> None:
        """A mate wait cut a window off (the learner is not told)."""

    def window_ended(self, window: WindowEnd, t: float) -> None:
        """A window ended (its measurement is asked for)."""

    def life_state(self, state: str, t: float) -> None:
        """The life state changed."""


class QuietEvents:
    """LoopEvents that tell nobody: a base for plugs that care about a few of them."""

    def ticked(self, out: TickOutput, t: float) -> None:
        """Nothing."""

    def evaluated(self, measured: Measured, evaluation: Evaluation, core: RobotCore) -> None:
        """Nothing."""

    def window_started(self, index: int, t: float) -> None:
        """Nothing."""

    def window_abandoned(self, index: int, t: float) -> None:
        """Nothing."""

    def window_ended(self, window: WindowEnd, t: float) -> None:
        """Nothing."""

    def life_state(self, state: str, t: float) -> None:
        """Nothing."""


class RobotLoop:
    """One robot's tick sequence; the same on the Pi and in the twin."""

    def __init__(
        self,
        core: RobotCore,
        tracking: WindowTracking,
        events: LoopEvents,
        mating: MatingPort | None = None,
    ) -> None:
        self.core = core
        self.tracking = tracking
        self.events = events
        self.mating = mating
        self.state = ""

    def _complete_ready(self) -> None:
        for measured in self.tracking.ready():
            window = measured.window
            navigator = self.core.navigator
            if measured.arena is not None and navigator is not None:
                navigator.see(measured.arena)
            evaluation = self.core.complete(window.index, measured.measurement, window.light_mean)
            self.events.evaluated(measured, evaluation, self.core)

    def step(self, t: float, sensors: SensorReadings) -> TickOutput:
        """One tick at time t with this tick's sensor readings; the core's output."""
        self._complete_ready()
        out = self.core.tick(t, sensors)
        self.events.ticked(out, t)
        if out.window_started is not None:
            self.tracking.start(out.window_started, t)
            self.events.window_started(out.window_started, t)
        if out.window_abandoned is not None:
            self.events.window_abandoned(out.window_abandoned, t)
        if self.mating is not None:
            self.mating.step(self.core, t)
        state = self.core.life.state.value
        if state != self.state:
            self.state = state
            self.events.life_state(state, t)
        if out.window_end is not None:
            self.tracking.end(out.window_end, t)
            self.events.window_ended(out.window_end, t)
            self._complete_ready()
        return out
