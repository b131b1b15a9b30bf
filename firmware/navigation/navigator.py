"""A robot's windows when it heads for the LEDs: learn gaits, then walk them there.

The robot first learns to walk as the thesis's robots did (its learner's windows, scored as
the config says); every window it plays goes into its repertoire with the twist the arena
measured. After `learn_windows` learning windows, and once some gait walks at least
`walk_m_s`, it tries a few of its gaits backwards
(`reversals` windows: a gait played backwards mostly walks and turns the other way, which
gives a robot whose learned gaits all curve one way the other sense), then navigates: each
window plays the planner's move towards the target (the mating area's centre, from GET
/api/arena), round robots in the way. When `stall_s` of walking does not bring its estimated
time to go down by a quarter of that time (a wall, a robot, gaits that do not do what they
did), it learns for `relearn_windows` more windows and navigates again. When the target lies
in a direction its gaits cannot walk (headings.py: a body that walks along one axis and
hardly turns), it learns a gait for that heading for `heading_windows` windows, at most
`headings` times, with a learner of its own (the rewards are not the walking learner's).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any, Literal

from firmware.brains.spline import time_reversed
from firmware.config import NavigationConfig
from firmware.learning.base import Learner
from firmware.navigation.arena_view import ArenaView, Point
from firmware.navigation.detour import aim
from firmware.navigation.headings import HeadingPhase, best_along, gap_bearing, heading_reward
from firmware.navigation.planner import PROGRESS_SHARE, PlannerSettings, plan, time_to_go
from firmware.navigation.pose import Pose, Twist
from firmware.navigation.repertoire import Repertoire

WindowKind = Literal["learn", "try", "walk", "head"]
WINDOW_KINDS: tuple[WindowKind, ...] = ("learn", "try", "walk", "head")
# A heading phase's learner: (the phase's number, its saved state or None for a new one,
# the gait a new one starts from).
HeadingLearners = Callable[[int, dict[str, Any] | None, dict[str, Any] | None], Learner]


# At most this many gaits are kept; closer than CLEARANCE_M (two robots' half-widths) to the
# straight way, another robot blocks it.
CAPACITY = 60
CLEARANCE_M = 0.4


@dataclass(frozen=True)
class Playing:
    """The window under way: a learner's proposal, a gait tried backwards, gait `gait` of the
    repertoire, or a heading learner's proposal."""

    kind: WindowKind
    genome: dict[str, Any]
    seconds: float
    gait: int | None = None
    expected: Pose | None = None  # where the planner expects a walk to end

    def to_json(self) -> dict[str, Any]:
        """Its checkpoint JSON."""
        return {
            "kind": self.kind,
            "genome": self.genome,
            "seconds": self.seconds,
            "gait": self.gait,
            "expected": None if self.expected is None else self.expected.to_json(),
        }


class Navigator:
    """Chooses each window's gait and length; learns the gaits' twists from the arena."""

    def __init__(
        self,
        settings: NavigationConfig,
        cycle_s: float,
        window_s: float,
        planner: PlannerSettings | None = None,
        heading_learners: HeadingLearners | None = None,
    ) -> None:
        self.settings = settings  # robot.toml's [navigation]
        self.heading_learners = heading_learners  # None: no heading phases
        self.planner = planner or PlannerSettings()
        self.cycle_s = cycle_s
        self.window_s = window_s
        self.target: Point | None = None  # floor (m); None until the arena says
        self.floor: Point | None = None
        self.others: tuple[Point, ...] = ()
        self.aim: Point | None = None  # the target, or a waypoint round a robot in the way
        self.repertoire = Repertoire(CAPACITY)
        self.learn_left = settings.learn_windows
        self.trials: list[dict[str, Any]] = []  # genomes to try (gaits played backwards)
        self.best_to_go_s = math.inf  # the estimated time to go the last time it fell enough
        self.since_best_s = 0.0
        self.stalls = 0
        self.headings_left = settings.headings if heading_learners is not None else 0
        self.heading: HeadingPhase | None = None  # the heading being learned
        self._heading_learner: Learner | None = None
        self.playing: Playing | None = None

    def see(self, arena: ArenaView) -> None:
        """What the arena said at the last window's end."""
        self.target, self.floor, self.others = arena.target, arena.floor, arena.others

    def first(self, proposal: dict[str, Any]) -> Playing:
        """The first window: the learner's first proposal (or the resumed window)."""
        if self.playing is None:
            self.playing = Playing("learn", proposal, self.window_s)
        return self.playing

    def finished(self, start: Pose | None, end: Pose | None, seconds: float) -> None:
        """The window under way ended; the arena saw it go from `start` to `end`."""
        playing = self.playing
        if playing is None or start is None or end is None or not seconds > 0.0:
            return
        twist = Twist.between(start, end, seconds)
        if playing.kind == "learn":
            self.repertoire.add(playing.genome, twist, seconds)
            if self.learn_left > 0:  # a learning phase's window (not one for want of a plan)
                self.learn_left -= 1
                if self.learn_left == 0 and not self._walks():
                    self.learn_left = 1  # nothing walks yet: the phase goes on
                if self.learn_left == 0:
                    self._queue_reversals()
        elif playing.kind == "try":
            self.repertoire.add(playing.genome, twist, seconds, origin="reversed")
        elif playing.kind == "head":
            self.repertoire.add(playing.genome, twist, seconds, origin="heading")
            self._heading_told(start, end, seconds)
        else:
            assert playing.gait is not None
            self.repertoire.update(playing.gait, twist, seconds)
            if self.target is not None:
                self._watch_progress(end, seconds)

    def _walks(self) -> bool:
        """Whether some gait walks at least `walk_m_s`."""
        fastest = max((g.twist.speed_m_s for g in self.repertoire.gaits), default=0.0)
        return fastest >= self.settings.walk_m_s

    def _queue_reversals(self) -> None:
        for index in self.repertoire.to_reverse(self.settings.reversals):
            self.repertoire.mark_reversal_tried(index)
            genome = self.repertoire.gaits[index].genome
            if genome.get("kind") == "spline":
                self.trials.append(time_reversed(genome))

    def _heading_told(self, start: Pose, end: Pose, seconds: float) -> None:
        """A heading window's reward to its learner; at the phase's end, its best gait is
        tried backwards too (it mostly walks the opposite heading)."""
        phase, learner = self.heading, self._heading_learner
        if phase is None or learner is None:
            return
        learner.tell(heading_reward(start, end, seconds, phase.bearing))
        if phase.windows_left > 1:
            self.heading = replace(phase, windows_left=phase.windows_left - 1)
            return
        best = learner.best()
        if best is not None and best[0].get("kind") == "spline":
            self.trials.append(time_reversed(best[0]))
        self.heading, self._heading_learner = None, None

    def _start_heading(self, pose: Pose, x: float, y: float) -> bool:
        """A heading phase towards (x, y) when it lies in a gap and phases are left."""
        if self.headings_left == 0 or self.heading_learners is None:
            return False
        bearing = gap_bearing(self.repertoire, pose, x, y, self.planner)
        if bearing is None:
            return False
        number = self.settings.headings - self.headings_left
        self.headings_left -= 1
        start = self.repertoire.gaits[best_along(self.repertoire, bearing)].genome
        self._heading_learner = self.heading_learners(number, None, start)
        self.heading = HeadingPhase(bearing, self.settings.heading_windows, number)
        return True

    def _watch_progress(self, end: Pose, seconds: float) -> None:
        assert self.target is not None
        to_go = time_to_go(self.repertoire, end, *self.target, self.planner)
        if to_go <= self.best_to_go_s - PROGRESS_SHARE * (self.since_best_s + seconds):
            self.best_to_go_s, self.since_best_s = to_go, 0.0
            return
        self.since_best_s += seconds
        if self.since_best_s >= self.settings.stall_s:
            self.stalls += 1
            self.learn_left = self.settings.relearn_windows
            self.best_to_go_s, self.since_best_s = math.inf, 0.0

    def next(self, pose: Pose | None, propose: Callable[[], dict[str, Any]]) -> Playing:
        """The next window: learning while there are learning windows left (or nothing to
        plan with), else the planner's move from `pose`."""
        move = None
        self.aim = None
        if self.learn_left == 0 and self.trials:
            self.playing = Playing("try", self.trials.pop(0), self.window_s)
            return self.playing
        planning = self.learn_left == 0 and self._heading_learner is None
        if planning and pose is not None and self.target is not None:
            self.aim = aim((pose.x, pose.y), self.target, self.others, CLEARANCE_M, self.floor)
            if not self._start_heading(pose, *self.aim):
                move = plan(
                    self.repertoire, pose, *self.aim, self.cycle_s, self.window_s, self.planner
                )
        if self.learn_left == 0 and self._heading_learner is not None:
            self.playing = Playing("head", self._heading_learner.ask(), self.window_s)
        elif move is None:
            self.playing = Playing("learn", propose(), self.window_s)
        else:
            genome = self.repertoire.gaits[move.gait].genome
            self.playing = Playing("walk", genome, move.seconds, move.gait, move.expected)
        return self.playing

    def state(self) -> dict[str, Any]:
        """Everything needed to resume, as JSON."""
        heading = None
        if self.heading is not None and self._heading_learner is not None:
            heading = {**self.heading.to_json(), "learner": self._heading_learner.state()}
        return {
            "target": None if self.target is None else list(self.target),
            "repertoire": self.repertoire.to_json(),
            "learn_left": self.learn_left,
            "trials": self.trials,
            "best_to_go_s": None if math.isinf(self.best_to_go_s) else self.best_to_go_s,
            "since_best_s": self.since_best_s,
            "stalls": self.stalls,
            "headings_left": self.headings_left,
            "heading": heading,
            "playing": None if self.playing is None else self.playing.to_json(),
        }

    def restore(self, state: dict[str, Any], where: str) -> None:
        """Resume from `state()`'s JSON (ValueError naming the place when it is not one)."""
        self.repertoire = Repertoire.from_json(
            state.get("repertoire"), CAPACITY, f"{where}.repertoire"
        )
        target = state.get("target")
        self.target = (
            None if target is None else (_number(target, 0, where), _number(target, 1, where))
        )
        learn_left = state.get("learn_left")
        if not isinstance(learn_left, int) or learn_left < 0:
            raise ValueError(f"{where}.learn_left: expected an integer >= 0, got {learn_left!r}")
        self.learn_left = learn_left
        trials = state.get("trials", [])
        if not isinstance(trials, list) or not all(isinstance(g, dict) for g in trials):
            raise ValueError(f"{where}.trials: expected a list of brain genome objects")
        self.trials = list(trials)
        best = state.get("best_to_go_s")
        self.best_to_go_s = math.inf if best is None else float(best)
        self.since_best_s = float(state.get("since_best_s", 0.0))
        self.stalls = int(state.get("stalls", 0))
        headings_left = state.get("headings_left", self.headings_left)
        if not isinstance(headings_left, int) or headings_left < 0:
            raise ValueError(
                f"{where}.headings_left: expected an integer >= 0, got {headings_left!r}"
            )
        self.headings_left = headings_left if self.heading_learners is not None else 0
        heading = state.get("heading")
        self.heading, self._heading_learner = None, None
        if heading is not None and self.heading_learners is not None:
            self.heading = HeadingPhase.from_json(heading, f"{where}.heading")
            learner = heading.get("learner")
            if not isinstance(learner, dict):
                raise ValueError(f"{where}.heading.learner: expected a learner state object")
            self._heading_learner = self.heading_learners(self.heading.number, learner, None)
        playing = state.get("playing")
        self.playing = None if playing is None else _playing(playing, f"{where}.playing")


def _number(values: Any, index: int, where: str) -> float:
    if not isinstance(values, list) or len(values) != 2:
        raise ValueError(f"{where}.target: expected [x, y], got {values!r}")
    value = values[index]
    if not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{where}.target[{index}]: expected a finite number, got {value!r}")
    return float(value)


def _playing(value: Any, where: str) -> Playing:
    if not isinstance(value, dict) or value.get("kind") not in WINDOW_KINDS:
        raise ValueError(f"{where}: expected a window of kind {', '.join(WINDOW_KINDS)}")
    genome, seconds, gait = value.get("genome"), value.get("seconds"), value.get("gait")
    if not isinstance(genome, dict):
        raise ValueError(f"{where}.genome: expected a brain genome object")
    if not isinstance(seconds, int | float) or not seconds > 0.0:
        raise ValueError(f"{where}.seconds: expected a number > 0, got {seconds!r}")
    if value["kind"] == "walk" and not isinstance(gait, int):
        raise ValueError(f"{where}.gait: a walk needs its gait's index, got {gait!r}")
    return Playing(
        value["kind"], genome, float(seconds), gait, Pose.from_json(value.get("expected"))
    )
