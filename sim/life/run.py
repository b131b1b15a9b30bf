"""`python -m sim life`: the Triangle of Life end to end in the twin (the thesis' proof of concept).

1. Production builds the build packs of the spider and the gecko of Listings 5.1 / 5.2; each
   robot's firmware config is its pack's robot.toml (`firmware.config.load_config`), pointed
   at the loopback arena (tracking URL, arena key, mating ports, state files under --out).
2. The real arena server runs as `python -m arena serve` on loopback (sim.life.arena); the
   twin pushes tracking fixes to it (ground truth with --fast, else overhead frames through
   the arena's ArUco pipeline: sim.life.tracking).
3. In the thesis habitat (3.0 x 2.2 m, walls, two red LEDs in a corner; sim.world.photocell for
   what the hat's photocell reads) each robot runs its firmware unchanged on the twin's buses
   (sim.twin.FirmwareTwin) by the run's rules (sim.life.rules): by default RL PoWER B with
   Table 5.3's reward (eq. 5.3) measured by the arena's HTTP API through the firmware's
   TrackingClient, then navigation to the LEDs with the gaits it learned
   (firmware/navigation); the life machine turns a robot fertile at 85 % light and it
   stands still waiting for a mate (up to `wait_for_mate_s`); the firmware's mating agent
   (stepped in simulation time: sim.life.mating) does the signed UDP handshake on loopback
   and uploads the genome to the arena's mating server.
4. The mating server makes the child; its build pack comes from GET /api/offspring/<id>/
   build.zip (production, run by the arena); the child is born into the twin with the pack's
   robot.toml and the new marker id, and learns for a while.
Nothing is teleported: the parents start far from the LEDs and must walk there. A run that
does not get a child within its budgets says so and fails.
"""

from __future__ import annotations

import json
import math
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from arena.floor_plan import MATING_AREA
from firmware.config import (
    load_config,
)
from genome.formats import read_genome
from genome.formats.canonical_json import parse_json, write_json
from production.pack import PackOptions, build_pack
from sim.life.arena import ArenaKeys, ArenaProcess, free_udp_ports
from sim.life.robot import TwinRobot, distance_to_leds, life_config, robot_key_for
from sim.life.rules import DEFAULT_CHILD_S, DEFAULT_MAX_SIM_S, STEERING, LifeRules
from sim.life.tracking import CameraFeed, GroundTruthFeed
from sim.world.photocell import PhotocellModel
from sim.world.physics import PhysicsSettings
from sim.world.scene import ARENA_LEDS, World
from sim.world.servo_models import DEFAULT_SERVO

PARENTS = ("listing-spider", "listing-gecko")
# Where the parents start (floor m) and which way they face (rad). Both are more than 2 m
# from the LEDs. The spider's first gaits walk backwards (towards its core's -x), so it
# starts with its back to the LEDs; the gecko faces them.
FAR_STARTS = {"listing-spider": (0.9, 0.9, -2.55), "listing-gecko": (1.4, 0.45, 0.84)}
# `--start near` (tests only): 0.9-1.0 m from the LEDs, walking still needed; headings as far.
NEAR_STARTS = {"listing-spider": (2.05, 1.55, -2.55), "listing-gecko": (2.35, 1.2, 1.05)}
# `--start mating-area`: both parents start inside the mating area, as if they had walked there
# (the walk is skipped and the run says so): the demo of mature life, mating and birth.
MATING_AREA_STARTS = {"listing-spider": (2.6, 1.45, 2.2), "listing-gecko": (2.2, 1.85, -0.6)}
STARTS = {"far": FAR_STARTS, "near": NEAR_STARTS, "mating-area": MATING_AREA_STARTS}
CHILD_START = (0.8, 1.1, 0.0)
# The timeline in simulation time only (no wall clock): the same seed writes the same file.
EVENTS_FILE = "events.jsonl"
# What a run makes in OUT besides its files; a new run into the same OUT starts without them.
RUN_FOLDERS = ("arena", "robots", "build-packs")
CHILD_MIN_MOVE_M = 0.03  # the child must get at least this far from where it was born
# Where the photocell reads the 85 % threshold: the edge of the arena's mating area.
FERTILE_RADIUS_M = MATING_AREA.radius
FERTILE_THRESHOLD = 0.85


@dataclass(frozen=True)
class LifeOptions:
    """What `sim life` was asked to do (times are simulated seconds)."""

    out: Path
    seed: int = 2
    fast: bool = False
    max_sim_s: float = DEFAULT_MAX_SIM_S  # simulation time the parents have to become parents
    # Simulation time the child learns after its birth: 20 windows of 30 s. With the MG90S's
    # torque-speed line and the 4 s gait a newborn's first small-amplitude gaits move it a few
    # mm a minute (with 300 s, 10 windows, the demo's child moved 0.019 m).
    child_s: float = DEFAULT_CHILD_S
    start: str = "far"
    full_render_every: int = 0
    rules: LifeRules = STEERING
    servo: str = DEFAULT_SERVO  # the twin's servo model (sim.world.servo_models)
    gait_period_s: float | None = None  # None: the build pack's robot.toml

    @property
    def mate_wait_s(self) -> float:
        """How long a fertile parent stands still for a mate (simulated s)."""
        wait = self.rules.wait_for_mate_s
        return self.max_sim_s if wait is None else wait

    def __post_init__(self) -> None:
        if self.start not in STARTS:
            raise ValueError(f"start {self.start!r} is not one of {', '.join(STARTS)}")
        for name in ("max_sim_s", "child_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} = {value} must be > 0")


@dataclass(frozen=True)
class LifeEvent:
    """One line of the timeline."""

    t: float  # simulation time (s)
    wall: float  # wall-clock seconds since the run started
    kind: str  # built | born | evaluation | fertile | agreed | uploaded | child | ...
    robot: str
    detail: str
    data: dict[str, Any] = field(default_factory=dict, hash=False)


def life_light() -> PhotocellModel:
    """The robots' photocell in a life run: 85 % at the mating area's edge."""
    return PhotocellModel.for_fertile_radius(ARENA_LEDS, FERTILE_RADIUS_M, FERTILE_THRESHOLD)


class LifeRun:
    """The whole life cycle; `run()` returns the exit status and fills the timeline."""

    def __init__(self, options: LifeOptions, say: Callable[[str], None] = print) -> None:
        self.options = options
        self.say = say
        self.out = options.out.resolve()
        self.events: list[LifeEvent] = []
        self.robots: list[TwinRobot] = []
        self.child_moved_m: float | None = None
        self.started = time.monotonic()
        # The robots' simulated wall clock is this whole second plus the simulation time
        # (sim.life.mating): their messages' ages are simulation time.
        self.wall_epoch = math.floor(time.time())
        self.child: dict[str, Any] | None = None
        self.child_pack: Path | None = None
        self.child_robot: TwinRobot | None = None
        self.failure: str | None = None
        self.dashboard = ""
        self.feed_kind = "ground truth" if options.fast else "camera"
        self.camera_detection: float | None = None
        self.sim_s = 0.0

    # --- the timeline ----------------------------------------------------------------------

    def wall(self) -> float:
        """Wall-clock seconds since the run started."""
        return time.monotonic() - self.started

    def event(self, t: float, kind: str, robot: str, detail: str, **data: Any) -> None:
        """Record a timeline event, print its progress line and append it to events.jsonl."""
        entry = LifeEvent(t, self.wall(), kind, robot, detail, data)
        self.events.append(entry)
        self.say(f"[sim {t:7.1f} s | wall {entry.wall:6.1f} s] {robot:<16} {kind:<10} {detail}")
        line = {"t": round(t, 6), "kind": kind, "robot": robot, "detail": detail}
        with (self.out / EVENTS_FILE).open("a", encoding="utf-8") as handle:
            handle.write(json.dumps(line) + "\n")

    # --- set-up ----------------------------------------------------------------------------

    def _parent(
        self,
        name: str,
        marker: int,
        world: World,
        arena: ArenaProcess,
        ports: dict[str, int],
    ) -> TwinRobot:
        genome = read_genome(name)
        folder = self.out / "robots" / name
        folder.mkdir(parents=True, exist_ok=True)
        genome_path = folder / "genome.json"
        genome_path.write_text(write_json(genome))
        pack = self.out / "build-packs" / name
        summary = build_pack(genome, pack, PackOptions(marker_id=marker, name=name))
        self.event(
            0.0,
            "built",
            name,
            f"build pack {pack} ({len(summary.files)} files, {summary.mass_g:.0f} g PLA)",
            pack=str(pack),
        )
        arena.client.register_robot(marker, name, robot_key_for(folder))
        config = life_config(
            load_config(pack / "robot.toml"),
            arena.url,
            arena.public_key,
            genome_path,
            folder,
            ports[name],
            [p for n, p in ports.items() if n != name],
            self.options.seed * 10 + marker,
            self.options.rules,
            self.options.mate_wait_s,
            self.options.gait_period_s,
        )
        pose = STARTS[self.options.start][name]
        robot = TwinRobot(
            genome,
            config,
            world,
            pose,
            np.random.default_rng([self.options.seed, marker]),
            world.time,
            self.options.seed * 100 + marker,
            self,
            self.wall_epoch,
        )
        self.event(
            world.time,
            "born",
            name,
            f"marker {marker} at ({pose[0]:.2f}, {pose[1]:.2f}), "
            f"{distance_to_leds(pose[0], pose[1]):.2f} m from the LEDs",
        )
        return robot

    # --- the loop --------------------------------------------------------------------------

    def _tick_robot(self, r: TwinRobot, world: World, feed: GroundTruthFeed) -> None:
        r.tick(world.time, feed)

    def _right_fallen(self, t: float) -> None:
        """The operator rights robots that have lain on their back or side (sim.life.righting)."""
        for r in self.robots:
            righting = r.righter.check(t)
            if righting is not None:
                self.event(
                    t,
                    "righted",
                    r.name,
                    f"lay tilted {righting.tilt_deg:.0f} deg for {r.righter.delay_s:.0f} s: "
                    f"set upright at ({righting.x:.2f}, {righting.y:.2f}) by the operator",
                )

    def look_for_child(self, t: float, answer: Any) -> None:
        """Note the child an upload's answer says was born."""
        if self.child is not None or not isinstance(answer, dict):
            return
        child_id = answer.get("offspring")
        if answer.get("status") == "born" and isinstance(child_id, int):
            self.child = {"id": child_id, "t": t}

    def _birth(self, world: World, arena: ArenaProcess, ports: dict[str, int]) -> TwinRobot:
        assert self.child is not None
        child_id = int(self.child["id"])
        t = world.time
        document = arena.client.offspring(child_id)
        name = str(document["name"])
        genome = parse_json(json.dumps(document["genome"]), f"offspring {child_id}").genome
        self.child.update(
            name=name,
            parents=list(document["parents"]),
            operations=list(document.get("operations", [])),
            genome=genome,
            lineage=document.get("lineage"),
            parent_offers=document.get("parent_offers", []),
        )
        self.event(
            t,
            "child",
            name,
            f"offspring {child_id} of markers {document['parents']} "
            f"({', '.join(document.get('operations', []))})",
        )
        packs = self.out / "build-packs"
        # The newborn gets the next free marker (the parents have 1 and 2).
        marker = max(r.marker for r in self.robots) + 1
        arena.client.register_robot(marker, name, robot_key_for(self.out / "robots" / name))
        arena.client.build_pack(child_id, packs, marker)
        self.child_pack = packs / name
        pack_config = load_config(self.child_pack / "robot.toml")
        self.event(
            t,
            "built",
            name,
            f"build pack {self.child_pack} from /api/offspring/{child_id}/build.zip "
            f"(marker {pack_config.marker_id})",
            pack=str(self.child_pack),
        )
        folder = self.out / "robots" / name
        folder.mkdir(parents=True, exist_ok=True)
        genome_path = folder / "genome.json"
        genome_path.write_text(write_json(genome))
        ports["child"] = free_udp_ports(1)[0]
        for parent in self.robots:  # the newborn joins the robots' network
            parent.agent.transport.targets.append(("127.0.0.1", ports["child"]))
        config = life_config(
            pack_config,
            arena.url,
            arena.public_key,
            genome_path,
            folder,
            ports["child"],
            [ports[n] for n in PARENTS],
            self.options.seed * 10 + pack_config.marker_id,
            self.options.rules,
            self.options.mate_wait_s,
            self.options.gait_period_s,
        )
        robot = TwinRobot(
            genome,
            config,
            world,
            CHILD_START,
            np.random.default_rng([self.options.seed, 99]),
            t,
            self.options.seed * 100 + 99,
            self,
            self.wall_epoch,
        )
        self.event(
            t,
            "born",
            name,
            f"into the twin, marker {config.marker_id}, at ({CHILD_START[0]:.2f}, "
            f"{CHILD_START[1]:.2f}); learns for {self.options.child_s:.0f} s",
        )
        return robot

    def _clear_previous_run(self) -> None:
        """Remove what an earlier run made in OUT: its arena's store would be restored (fixes
        from later times, so this run's would be ignored as old), its robots' states reused."""
        cleared = [name for name in RUN_FOLDERS if (self.out / name).exists()]
        for name in cleared:
            shutil.rmtree(self.out / name)
        if cleared:
            self.say(f"{self.out}: cleared the previous run's {', '.join(cleared)}")

    def run(self) -> int:
        """Set up, live, report; 0 when a child was born, built and moved, else 1."""
        options = self.options
        self.out.mkdir(parents=True, exist_ok=True)
        self._clear_previous_run()
        (self.out / EVENTS_FILE).write_text("")
        keys = ArenaKeys.generate()
        # Each robot's UDP port is found free just before its transport binds it (the child's
        # at its birth): a port found at the start and bound minutes later could be taken
        # meanwhile, by another run of a sweep too, and the transports bind with SO_REUSEPORT,
        # so the two runs would silently share its datagrams.
        ports = dict(zip(PARENTS, free_udp_ports(len(PARENTS)), strict=True))
        markers = {name: i + 1 for i, name in enumerate(PARENTS)}
        light = life_light()
        with ArenaProcess(self.out / "arena", keys, [(m, n) for n, m in markers.items()]) as arena:
            self.dashboard = arena.url + "/"
            self.say(f"dashboard: {self.dashboard}  (arena server log: {arena.log_path})")
            self.say(
                f"tracking: {self.feed_kind}"
                + (
                    ""
                    if options.fast
                    else " (640x480 overhead frames, 5 per simulated second, ArUco pipeline)"
                )
            )
            with World(
                arena=True,
                settings=PhysicsSettings(servo=options.servo),
                light=light,
                visuals="none" if options.fast else "boxes",
            ) as world:
                feed: GroundTruthFeed = (
                    GroundTruthFeed(world, arena.client)
                    if options.fast
                    else CameraFeed(world, arena.client, options.full_render_every)
                )
                for name in PARENTS:
                    self.robots.append(self._parent(name, markers[name], world, arena, ports))
                self._live(world, arena, feed, ports)
                self._check_child_moved()
                feed.flush()
                if isinstance(feed, CameraFeed):
                    self.camera_detection = feed.detection_rate
            self.sim_s = world.time
            for r in self.robots:
                r.agent.close()
        return 0 if self.failure is None else 1

    def _check_child_moved(self) -> None:
        child = self.child_robot
        if child is None:
            return
        fix = child.robot.fix(0.0)
        moved = math.hypot(fix.x - child.start_fix.x, fix.y - child.start_fix.y)
        self.child_moved_m = moved  # kept: the world is gone when the report is written
        if self.failure is None and moved < CHILD_MIN_MOVE_M:
            self.failure = (
                f"the child {child.name} moved only {moved:.3f} m "
                f"(< {CHILD_MIN_MOVE_M} m) in its {self.options.child_s:.0f} s"
            )

    def _live(
        self, world: World, arena: ArenaProcess, feed: GroundTruthFeed, ports: dict[str, int]
    ) -> None:
        """Tick until the child has learnt for child_s, or the parents' budget is spent.

        Every decision here is taken on simulation time; the wall clock is only shown."""
        options = self.options
        live_started = self.wall()
        child_until = math.inf
        report_every = round(60.0 * world.settings.control_hz)
        righting_every = round(world.settings.control_hz)
        while True:
            for r in list(self.robots):
                self._tick_robot(r, world, feed)
            world.step()
            feed.observe()
            if options.rules.operator_rights and world.ticks % righting_every == 0:
                self._right_fallen(world.time)
            if self.child is not None and self.child_robot is None:
                self.child_robot = self._birth(world, arena, ports)
                self.robots.append(self.child_robot)
                child_until = world.time + options.child_s
            if world.time >= child_until:
                return
            if world.ticks % report_every == 0:
                self._progress(world.time, self.wall() - live_started, child_until)
            if self.child_robot is None and world.time >= options.max_sim_s:
                never = [r.name for r in self.robots if r.first_fertile is None]
                why = (
                    f"{', '.join(never)} did not reach the LEDs"
                    if never
                    else "both robots reached the LEDs, but not at the same time"
                )
                self.failure = (
                    f"no child within the budget of {options.max_sim_s:.0f} s of simulation: {why}"
                )
                return

    def _progress(self, t: float, spent_s: float, child_until: float) -> None:
        """The minute's progress line: where the robots are, the budget, the time left."""
        end = self.options.max_sim_s if self.child_robot is None else child_until
        left = max(0.0, end - t) * spent_s / t if t > 0.0 else math.nan
        self.say(
            f"[sim {t:7.1f} s | wall {self.wall():6.1f} s] "
            + "; ".join(
                f"{r.name} {r.state} at ({_xy(r)[0]:.2f}, {_xy(r)[1]:.2f}) "
                f"{distance_to_leds(*_xy(r)):.2f} m from the LEDs"
                for r in self.robots
            )
            + f" | budget {end:.0f} s, about {left:.0f} s of compute left"
        )


def _xy(r: TwinRobot) -> tuple[float, float]:
    fix = r.robot.fix(0.0)
    return fix.x, fix.y
