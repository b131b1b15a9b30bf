"""A headless PyBullet world: an infinite plane or the thesis arena, and robots in it.

The arena (FACTS §1, arena/vision's floor frame): 3.0 m along x by 2.2 m along y, origin in
a corner, z up, wooden walls 0.15 m high around it, two red mating LEDs in the corner at
(3.0, 2.2) either side of the mating area's centre (size and centre from arena.floor_plan).
Time is simulation time only: the world advances by whole control ticks of the physics
settings (one stepSimulation call of `steps_per_tick` sub-steps for the ideal motor, one call
per sub-step with the servo law applied before each for the other servo models), so the same
calls with the same settings give the same run.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable
from pathlib import Path
from types import TracebackType

import pybullet as pb

from arena.floor_plan import ARENA_SIZE_M, MATING_AREA
from genome.body import Body
from sim.body.builder import build_body
from sim.body.layout import body_layout
from sim.media.visuals import cad_available
from sim.twin.plausibility import PlausibilityMonitor
from sim.world.light import NO_LIGHTS, LightModel
from sim.world.physics import DEFAULT_PHYSICS, PhysicsSettings
from sim.world.robot import SimRobot
from sim.world.servo_models import substep_law

WALL_HEIGHT_M = 0.15
WALL_THICKNESS_M = 0.02
LED_HEIGHT_M = 0.2
LED_OFFSETS_M = ((0.04, -0.04), (-0.04, 0.04))  # across the corner's diagonal, 0.11 m apart
ARENA_LEDS = tuple(
    (MATING_AREA.x + dx, MATING_AREA.y + dy, LED_HEIGHT_M) for dx, dy in LED_OFFSETS_M
)
ARENA_START = (0.4, 0.4)  # robots start far from the mating corner (thesis ch. 5)
FLOOR_RGBA = (0.45, 0.45, 0.47, 1.0)  # grey carpet
WALL_RGBA = (0.62, 0.46, 0.30, 1.0)
ARENA_LIGHT = LightModel(ARENA_LEDS)


class World:
    """One physics client (DIRECT) with a floor, maybe walls and LEDs, and robots."""

    def __init__(
        self,
        arena: bool = False,
        settings: PhysicsSettings = DEFAULT_PHYSICS,
        light: LightModel | None = None,
        visuals: str = "none",
    ) -> None:
        self.settings = settings
        self.arena = arena
        self.light = light if light is not None else (ARENA_LIGHT if arena else NO_LIGHTS)
        if visuals == "cad" and not cad_available():
            visuals = "boxes"
        self.visuals = visuals
        self.client = pb.connect(pb.DIRECT)
        self._mesh_dir: tempfile.TemporaryDirectory[str] | None = None
        if visuals == "cad":
            self._mesh_dir = tempfile.TemporaryDirectory(prefix="sim-meshes-")
        self.robots: list[SimRobot] = []
        self.ticks = 0
        c = self.client
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0.0, 0.0, -settings.gravity_m_s2, physicsClientId=c)
        # The ideal motor is PyBullet's own controller: one call steps a whole control tick.
        # A sub-step servo law is applied before every sub-step: one call per sub-step.
        self._substeps = substep_law(settings.servo_model) is not None
        pb.setPhysicsEngineParameter(
            fixedTimeStep=settings.time_step_s if self._substeps else settings.control_period_s,
            numSubSteps=1 if self._substeps else settings.steps_per_tick,
            numSolverIterations=settings.solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        self._build_floor()

    def _static_box(
        self,
        centre: tuple[float, float, float],
        half: tuple[float, float, float],
        rgba: tuple[float, ...],
    ) -> int:
        c = self.client
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
        visual = -1
        if self.visuals != "none":
            visual = pb.createVisualShape(
                pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c
            )
        body = pb.createMultiBody(0.0, shape, visual, centre, physicsClientId=c)
        pb.changeDynamics(
            body, -1, lateralFriction=self.settings.lateral_friction, physicsClientId=c
        )
        return int(body)

    def _build_floor(self) -> None:
        c = self.client
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
        self.floor = pb.createMultiBody(0.0, plane, -1, (0.0, 0.0, 0.0), physicsClientId=c)
        pb.changeDynamics(
            self.floor,
            -1,
            lateralFriction=self.settings.lateral_friction,
            restitution=self.settings.restitution,
            physicsClientId=c,
        )
        if self.visuals != "none":
            cx, cy = (ARENA_SIZE_M[0] / 2, ARENA_SIZE_M[1] / 2) if self.arena else (0.0, 0.0)
            span = (ARENA_SIZE_M[0] / 2, ARENA_SIZE_M[1] / 2) if self.arena else (10.0, 10.0)
            visual = pb.createVisualShape(
                pb.GEOM_BOX,
                halfExtents=(span[0], span[1], 0.001),
                rgbaColor=FLOOR_RGBA,
                physicsClientId=c,
            )
            pb.createMultiBody(0.0, -1, visual, (cx, cy, -0.0007), physicsClientId=c)
        if not self.arena:
            return
        w, h, t = ARENA_SIZE_M[0], ARENA_SIZE_M[1], WALL_THICKNESS_M
        z = WALL_HEIGHT_M / 2
        for centre, half in (
            ((w / 2, -t / 2, z), (w / 2 + t, t / 2, z)),
            ((w / 2, h + t / 2, z), (w / 2 + t, t / 2, z)),
            ((-t / 2, h / 2, z), (t / 2, h / 2, z)),
            ((w + t / 2, h / 2, z), (t / 2, h / 2, z)),
        ):
            self._static_box(centre, half, WALL_RGBA)
        if self.visuals != "none":
            for led in ARENA_LEDS:
                visual = pb.createVisualShape(
                    pb.GEOM_SPHERE,
                    radius=0.012,
                    rgbaColor=(1.0, 0.05, 0.05, 1.0),
                    physicsClientId=c,
                )
                pb.createMultiBody(0.0, -1, visual, led, physicsClientId=c)

    @property
    def time(self) -> float:
        """Simulation time (s): whole ticks, so no rounding drift."""
        return self.ticks / self.settings.control_hz

    def add_robot(
        self,
        body: Body,
        name: str,
        position: tuple[float, float] | None = None,
        heading: float | None = None,
        marker: int = 0,
    ) -> SimRobot:
        """Drop a robot (at rest, all joints 0) with its core centre over `position`."""
        if position is None:
            position = ARENA_START if self.arena else (0.0, 0.0)
        if heading is None:
            heading = math.atan2(ARENA_LEDS[0][1] - position[1], ARENA_LEDS[0][0] - position[0])
            if not self.arena:
                heading = 0.0
        mesh_dir = Path(self._mesh_dir.name) if self._mesh_dir is not None else None
        built = build_body(
            body_layout(body), self.client, self.settings, position, heading, self.visuals, mesh_dir
        )
        robot = SimRobot(name, marker, built, self.client, self.settings)
        self.robots.append(robot)
        return robot

    def plausibility_monitor(self, robot: SimRobot) -> PlausibilityMonitor:
        """A per-tick plausibility record of one of this world's robots (sim.twin.plausibility)."""
        return PlausibilityMonitor(robot, self.floor, self.settings.lateral_friction**2)

    def remove_robot(self, robot: SimRobot) -> None:
        """Take a robot out of the world."""
        robot.remove()
        self.robots.remove(robot)

    def step(self, check: bool = True, before_substep: Callable[[], None] | None = None) -> None:
        """Advance one control tick; with `check`, raise SimulationError for a broken robot.

        `before_substep` (test rigs: external loads) runs before every physics sub-step, after
        the servo laws; with the ideal motor a tick is one call, so it runs once.
        """
        client = self.client
        if self._substeps:
            driven = [robot for robot in self.robots if robot.hinge_count]
            for robot in driven:
                robot.begin_tick()
            for _ in range(self.settings.steps_per_tick):
                for robot in driven:
                    robot.drive_substep()
                if before_substep is not None:
                    before_substep()
                pb.stepSimulation(physicsClientId=client)
        else:
            if before_substep is not None:
                before_substep()
            pb.stepSimulation(physicsClientId=client)
        self.ticks += 1
        if check:
            t = self.time
            for robot in self.robots:
                robot.check(t)

    def close(self) -> None:
        """Disconnect the physics client and drop cached meshes."""
        if self.client >= 0:
            pb.disconnect(physicsClientId=self.client)
            self.client = -1
        if self._mesh_dir is not None:
            self._mesh_dir.cleanup()
            self._mesh_dir = None

    def __enter__(self) -> World:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
