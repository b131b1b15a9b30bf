"""What drives a simulated robot each tick: a brain straight onto the joints, or the firmware.

`DirectController` is the reference (and the fast path for studies): the brain's targets go
straight to the joint motors. `FirmwareController` runs the robot's firmware on the twin
buses and does the arena's part of an evaluation window: on a window start it restarts the
robot's trail, on a window end it measures displacement, path and duration from the trail
(the tracking server's own logic, arena.server.trails, fed with ground-truth fixes) and hands
that to the firmware, which tells its learner.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from arena.floor_plan import ARENA_SIZE_M, MATING_AREA
from arena.server.trails import FitnessReport, Trail, TrailParams
from firmware.brains.base import NO_SENSORS, Brain
from firmware.navigation.arena_view import ArenaView
from firmware.runtime.core import Evaluation, RobotCore, TickOutput, WindowEnd
from firmware.runtime.loop import Measured, QuietEvents, RobotLoop
from firmware.tracking import WindowMeasurement, walked_path
from sim.twin.firmware import FirmwareTwin
from sim.twin.plausibility import Plausibility, PlausibilityMonitor
from sim.world.robot import CoreMotion, SimRobot

TRACKING_EVERY_TICKS = 2  # 25 fixes per second, about an overhead webcam's rate
DEFAULT_TRAIL = TrailParams()


@dataclass(frozen=True)
class EvaluationRecord:
    """One finished evaluation window as the arena saw it and the firmware scored it."""

    robot: str
    index: int
    started_s: float
    ended_s: float
    displacement_m: float
    path_m: float
    duration_s: float
    fitness: float | None
    reason: str
    light_mean: float | None
    plausibility: Plausibility | None = None

    @property
    def speed_m_s(self) -> float:
        """Straight-line speed over the window."""
        return self.displacement_m / self.duration_s if self.duration_s > 0.0 else 0.0


class DirectController:
    """A brain's targets straight onto the joints (no firmware, no sensors)."""

    def __init__(self, robot: SimRobot, brain: Brain, period_s: float) -> None:
        if brain.hinge_count != robot.hinge_count:
            raise ValueError(
                f"robot {robot.name}: the brain drives {brain.hinge_count} hinges, the body "
                f"has {robot.hinge_count}"
            )
        self.robot = robot
        self.brain = brain
        self.period = period_s

    def tick(self, t: float) -> None:
        """Set this tick's targets."""
        self.robot.set_targets(self.brain.step(t, self.period, NO_SENSORS).tolist())


class _TrailTracking:
    """The arena's part of a window, done on the twin's ground-truth trail."""

    def __init__(self, robot: SimRobot, trail: Trail, arena: ArenaView | None = None) -> None:
        self.robot = robot
        self.trail = trail
        self.arena = arena  # what a navigating robot is told about the floor plan
        self.motion: CoreMotion | None = None  # this tick's physics state
        self.tracked = False  # whether this tick's fix is in the trail already
        self.report: FitnessReport | None = None
        self._ready: list[Measured] = []

    def start(self, index: int, t: float) -> None:
        self.trail.start(t)

    def end(self, window: WindowEnd, t: float) -> None:
        if not self.tracked:
            self.trail.add(self.robot.fix(t, self.motion))
        report = self.report = self.trail.report(t)
        measurement = (
            WindowMeasurement.of(
                report.displacement,
                report.path,
                report.duration,
                self._towards_light(),
                self.trail.poses(),
            )
            if report.valid
            else None
        )
        self._ready.append(Measured(window, measurement, arena=self.arena))

    def ready(self) -> list[Measured]:
        ready, self._ready = self._ready, []
        return ready

    def _towards_light(self) -> float | None:
        """Eq. 6.2 towards the floor plan's LEDs, as the arena's ?target_ref=light answers."""
        window = self.trail.window
        if window.x is None or window.y is None:
            return None
        directed = self.trail.directed(MATING_AREA.bearing_from(window.x, window.y))
        return None if directed is None else directed.projection


class _Records(QuietEvents):
    """Each finished window as an EvaluationRecord, with its plausibility figures."""

    def __init__(
        self, name: str, tracking: _TrailTracking, monitor: PlausibilityMonitor | None
    ) -> None:
        self.name = name
        self.tracking = tracking
        self.monitor = monitor
        self.records: list[EvaluationRecord] = []
        self.last: EvaluationRecord | None = None

    def ticked(self, out: TickOutput, t: float) -> None:
        monitor = self.monitor
        if monitor is not None:
            if out.window_started is not None:
                monitor.take()  # the window's figures start now
            monitor.sample()

    def evaluated(self, measured: Measured, evaluation: Evaluation, core: RobotCore) -> None:
        end, report = measured.window, self.tracking.report
        assert report is not None, "a window is measured before it is evaluated"
        record = EvaluationRecord(
            self.name,
            end.index,
            end.started_s,
            end.ended_s,
            report.displacement,
            walked_path(report.path, report.displacement),
            report.duration,
            evaluation.fitness,
            evaluation.reason,
            end.light_mean,
            self.monitor.take() if self.monitor is not None else None,
        )
        self.records.append(record)
        self.last = record


class FirmwareController:
    """The firmware in the loop, plus the tracking server's trail and window measurement."""

    def __init__(
        self,
        twin: FirmwareTwin,
        clock: Callable[[], float],
        trail_params: TrailParams = DEFAULT_TRAIL,
        monitor: PlausibilityMonitor | None = None,
    ) -> None:
        self.twin = twin
        self.robot = robot = twin.robot
        self.trail = Trail(trail_params, clock())
        self.monitor = monitor  # per-window plausibility figures, when given
        # A navigating robot is told the floor plan's mating area (the robot alone on it).
        arena = None
        if twin.core.navigator is not None:
            arena = ArenaView((MATING_AREA.x, MATING_AREA.y), ARENA_SIZE_M)
        self._tracking = _TrailTracking(robot, self.trail, arena)
        self._events = _Records(robot.name, self._tracking, monitor)
        self.loop = RobotLoop(twin.core, self._tracking, self._events)
        self.records = self._events.records
        self._ticks = 0

    def tick(self, t: float) -> EvaluationRecord | None:
        """One firmware tick; the evaluation that finished at it, if one did."""
        robot, tracking = self.robot, self._tracking
        motion = robot.core_state()  # the physics has not moved since: one read
        ticks = self._ticks
        tracking.motion = motion
        tracking.tracked = ticks % TRACKING_EVERY_TICKS == 0
        if tracking.tracked:
            self.trail.add(robot.fix(t, motion))
        self._ticks = ticks + 1
        self._events.last = None
        sensors = self.twin.sense(motion)
        out = self.loop.step(t, sensors)
        self.twin.actuate(out)
        return self._events.last

    def best_speed(self) -> float:
        """The fastest window so far (m/s)."""
        return max((r.speed_m_s for r in self.records), default=0.0)


def finite(value: float | None) -> float | None:
    """The value if it is a finite number, else None (for JSON lines)."""
    return value if value is not None and math.isfinite(value) else None
