"""One robot of a life run: its firmware on the twin, its clients, and its loop's plugs.

`LifePorts` plugs the firmware's own loop (firmware.runtime.loop.RobotLoop) for the twin:
windows are tracked by the loopback arena (fixes flushed first, then the firmware's
TrackingClient), the mating agent steps in simulation time, and what happens becomes the
run's timeline (through its `Narrator`: sim.life.run.LifeRun).
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from arena.floor_plan import MATING_AREA
from firmware.config import (
    DEFAULT_WAIT_FOR_MATE_S,
    LearnerConfig,
    PathsConfig,
    RobotConfig,
)
from firmware.credentials import generate_key_file, load_key_file
from firmware.learning.base import Learner
from firmware.mating.credentials import fetched_credentials
from firmware.runtime.core import Evaluation, RobotCore, TickOutput, WindowEnd
from firmware.runtime.learners import make_learner
from firmware.runtime.logs import JsonFormatter
from firmware.runtime.loop import Measured, QuietEvents, RobotLoop
from firmware.runtime.mating_step import mating_step
from firmware.runtime.service import tracking_client
from genome.genome import Genome
from sim.life.arena import ArenaError
from sim.life.mating import SimTimeMatingAgent
from sim.life.righting import Righter
from sim.life.rules import LifeRules
from sim.life.tracking import GroundTruthFeed
from sim.twin.firmware import FirmwareTwin
from sim.world.robot import SimRobot
from sim.world.scene import World


@dataclass(frozen=True)
class EvaluationPoint:
    """One finished evaluation as the robot's firmware scored it."""

    robot: str
    index: int
    t: float
    fitness: float | None
    displacement_m: float
    path_m: float
    light: float | None
    distance_m: float  # from the LEDs' middle at the window's end
    light_gain: float | None = None


def distance_to_leds(x: float, y: float) -> float:
    """Floor distance (m) from a point to the middle of the two LEDs."""
    return MATING_AREA.distance(x, y)


def robot_key_for(folder: Path) -> str:
    """Make a robot's key pair in folder/robot.key, as at its build; its public key."""
    return generate_key_file(folder / "robot.key", overwrite=True).public_hex


def robot_logger(name: str, path: Path) -> logging.Logger:
    """A JSON-lines logger (the firmware's format) writing to `path` only."""
    logger = logging.getLogger(f"sim.life.{name}.{id(path)}")
    for handler in list(logger.handlers):
        logger.removeHandler(handler)
        handler.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(path, encoding="utf-8")
    handler.setFormatter(JsonFormatter())
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    logger.propagate = False
    return logger


def life_config(
    pack_config: RobotConfig,
    arena_url: str,
    arena_public_key: str,
    genome_path: Path,
    state_dir: Path,
    port: int,
    peers: list[int],
    seed: int,
    rules: LifeRules,
    wait_for_mate_s: float = DEFAULT_WAIT_FOR_MATE_S,
    gait_period_s: float | None = None,
) -> RobotConfig:
    """A build pack's robot.toml pointed at the loopback arena and this run's files, with the
    run's rules (windows, fitness, learner) and mate wait (and a gait period other than the
    pack's)."""
    mating = dataclasses.replace(
        pack_config.mating,
        port=port,
        peers=tuple(f"127.0.0.1:{p}" for p in peers),
        genome=genome_path,
        server_url="",
        wait_for_mate_s=wait_for_mate_s,
    )
    tracking = dataclasses.replace(pack_config.tracking, url=arena_url, timeout_s=10.0, retries=2)
    params = dict(pack_config.learner.params)
    if rules.reward_memory != 1.0:
        params["reward_memory"] = rules.reward_memory
    params["variant"] = rules.variant
    learner = LearnerConfig("rlpower", seed, params)
    paths = PathsConfig(
        checkpoint=state_dir / "checkpoint.json",
        log=state_dir / "firmware.log",
        heartbeat=state_dir / "heartbeat",
        key=state_dir / "robot.key",
    )
    brain = pack_config.brain
    if gait_period_s is not None:
        brain = dataclasses.replace(brain, gait_period_s=gait_period_s)
    return pack_config.replace(
        tracking=tracking,
        mating=mating,
        fitness=rules.fitness,
        navigation=rules.navigation,
        arena_public_key=arena_public_key,
        learner=learner,
        brain=brain,
        paths=paths,
        evaluation_time_s=rules.evaluation_s,
    )


class TwinRobot:
    """One robot of the run: its firmware on the twin, its tracking client and mating agent."""

    def __init__(
        self,
        genome: Genome,
        config: RobotConfig,
        world: World,
        pose: tuple[float, float, float],
        rng: np.random.Generator,
        born_s: float,
        mating_seed: int,
        narrator: Narrator,
        wall_epoch: int,
    ) -> None:
        self.name = config.name
        self.genome = genome
        self.config = config
        self.born_s = born_s
        self.robot: SimRobot = world.add_robot(
            genome.body, config.name, pose[:2], pose[2], config.marker_id
        )
        self.righter = Righter(self.robot)  # the operator who puts it back on its feet
        self.learner: Learner | None = make_learner(config)
        self.twin = FirmwareTwin(
            self.robot, config, self.learner, world.settings, world.light, lambda: world.time, rng
        )
        # The twin's FirmwareTwin made its own core from the same config and learner.
        self.logger = robot_logger(config.name, config.paths.log)
        key = load_key_file(config.paths.key)  # made at its "build" (robot_key_for)
        self.tracking = tracking_client(config, key)
        credentials = fetched_credentials(
            tracking_client(config, key), key, config.arena_public_key, lambda: world.time
        )
        self.agent = SimTimeMatingAgent(
            config, genome, self.logger, credentials, mating_seed, wall_epoch
        )
        self.evaluations: list[EvaluationPoint] = []
        self.state = ""
        self.states: list[tuple[float, str]] = []  # (sim t, life state) at every change
        self.first_fertile: tuple[float, float] | None = None  # (sim t, wall s)
        self.start_fix = self.robot.fix(world.time)
        self.ports = LifePorts(self, narrator)
        self.loop = RobotLoop(self.twin.core, self.ports, self.ports, self.ports)

    def tick(self, t: float, feed: GroundTruthFeed) -> TickOutput:
        """One tick of the robot's firmware at simulation time t."""
        self.ports.feed, self.ports.now = feed, t
        out = self.loop.step(t, self.twin.sense())
        self.twin.actuate(out)
        return out

    @property
    def marker(self) -> int:
        """The robot's marker id."""
        return self.config.marker_id


class Narrator(Protocol):
    """The run a robot tells what happens to it (sim.life.run.LifeRun)."""

    def event(self, t: float, kind: str, robot: str, detail: str, **data: Any) -> None:
        """A timeline event."""

    def say(self, text: str) -> None:
        """A progress line."""

    def wall(self) -> float:
        """Wall-clock seconds since the run started."""

    def look_for_child(self, t: float, answer: Any) -> None:
        """The mating server's answer to an upload (a child may be born)."""


def _played(evaluation: Evaluation, end: WindowEnd) -> str:
    """What the window played: a learner's proposal, or a gait of the repertoire (its length)."""
    seconds = end.ended_s - end.started_s
    if evaluation.kind != "walk" or evaluation.gait is None:
        return f"{evaluation.kind:<5} {seconds:4.0f} s"
    return f"gait {evaluation.gait:>2} {seconds:3.0f} s"


class LifePorts(QuietEvents):
    """The twin's plugs of one robot's firmware loop in a life run."""

    def __init__(self, robot: TwinRobot, narrator: Narrator) -> None:
        self.r = robot
        self.narrator = narrator
        self.feed: GroundTruthFeed | None = None  # the run's tracking feed, set before ticks
        self.now = 0.0  # this tick's simulation time
        self._ready: list[Measured] = []

    def _flush(self) -> None:
        if self.feed is not None:
            self.feed.flush()

    # --- WindowTracking: the loopback arena ---------------------------------------------------

    def start(self, index: int, t: float) -> None:
        self._flush()
        self.r.tracking.start_window()

    def end(self, window: WindowEnd, t: float) -> None:
        self._flush()
        tracking = self.r.tracking
        measurement = tracking.fetch_measurement()
        arena = None
        if self.r.twin.core.navigator is not None:  # as the robot's tracking worker asks
            arena = tracking.fetch_arena()
        self._ready.append(Measured(window, measurement, arena=arena))

    def ready(self) -> list[Measured]:
        ready, self._ready = self._ready, []
        return ready

    # --- MatingPort: the agent in simulation time --------------------------------------------

    def step(self, core: RobotCore, t: float) -> None:
        r = self.r
        r.agent.step(t)
        drained = list(r.agent.events.queue)  # what mating_step is about to hand the life machine
        mating_step(core, r.learner, r.agent, r.logger)
        for item in drained:
            partner = None if item.agreement is None else item.agreement.partner
            if item.kind in ("agreed", "uploaded", "refused"):
                detail = f"partner {partner}: {item.detail}".strip(": ")
                self.narrator.event(t, item.kind, r.name, detail)
                if item.kind == "uploaded":
                    self.narrator.look_for_child(t, item.upload.answer if item.upload else None)

    # --- LoopEvents: the run's timeline ---------------------------------------------------------

    def window_abandoned(self, index: int, t: float) -> None:
        self.narrator.event(
            t,
            "waiting",
            self.r.name,
            f"stands still for a mate (up to {self.r.config.mating.wait_for_mate_s:.0f} s); "
            f"window #{index} dropped",
        )

    def life_state(self, state: str, t: float) -> None:
        r = self.r
        was, r.state = r.state, state
        r.states.append((t, state))
        try:
            if not r.tracking.report_state(state):
                raise ArenaError(f"report_state: {r.tracking.last_error}")
        except ArenaError as error:
            self.narrator.say(f"warning: {error}")
        if state == "fertile" and r.first_fertile is None:
            r.first_fertile = (t, self.narrator.wall())
            fix = r.robot.fix(t)
            self.narrator.event(
                t,
                "fertile",
                r.name,
                f"light {r.twin.last_light or 0.0:.2f} at ({fix.x:.2f}, {fix.y:.2f}), "
                f"{distance_to_leds(fix.x, fix.y):.2f} m from the LEDs, after "
                f"{r.twin.core.evaluations} evaluations",
            )
        elif state in ("mating", "cooldown"):
            self.narrator.event(t, state, r.name, "life state")
        elif was == "fertile" and state in ("learning", "evaluating"):
            fix = r.robot.fix(t)
            self.narrator.event(
                t,
                "lost",
                r.name,
                f"lost fertility: light {r.twin.last_light or 0.0:.2f} at ({fix.x:.2f}, "
                f"{fix.y:.2f}), {distance_to_leds(fix.x, fix.y):.2f} m from the LEDs; "
                "walks and learns again",
            )

    def evaluated(self, measured: Measured, evaluation: Evaluation, core: RobotCore) -> None:
        r, end, measurement = self.r, measured.window, measured.measurement
        t = self.now
        fix = r.robot.fix(t)
        point = EvaluationPoint(
            r.name,
            end.index,
            t,
            evaluation.fitness,
            0.0 if measurement is None else measurement.displacement_m,
            0.0 if measurement is None else measurement.path_m,
            end.light_mean,
            distance_to_leds(fix.x, fix.y),
            end.light_gain,
        )
        r.evaluations.append(point)
        fitness = "-" if point.fitness is None else f"{point.fitness:.3g}"
        light = "-" if point.light is None else f"{point.light:.2f}"
        if point.light_gain is not None:
            light += f" (gain {point.light_gain:+.2f})"
        self.narrator.event(
            t,
            "evaluation",
            r.name,
            f"#{end.index:<3d} {_played(evaluation, end)}  fitness {fitness:>6}  "
            f"moved {point.displacement_m:.2f} m  "
            f"light {light}  {point.distance_m:.2f} m from the LEDs"
            + ("" if evaluation.reason == "ok" else f"  ({evaluation.reason})"),
        )
