"""How the arena server learns where the twin's robots are: ground truth, or the overhead camera.

Both feeds collect fixes as simulation time passes and push them in batches to the arena's
POST /api/tracking/fixes with the tracker key (`flush` before any fitness request, so the
server has seen the window to its end).

- `GroundTruthFeed` (`--fast`): each robot's true core pose, 25 times a second.
- `CameraFeed` (default): overhead frames through the arena's real vision pipeline
  (`arena.vision.tracker.Tracker`: ArUco detection, floor mapping, pose filter). The floor
  calibration comes from `calibrate_floor` on a rendered frame of four 100 mm reference
  markers (ids 40-43) near the arena's corners, as a lab does with printed ones. Frames are
  640 x 480 (about 4.7 mm per pixel, robot markers about 15 px) at 5 per second of simulation
  time, the 2016 camera's rate. PyBullet's TINY_RENDERER needs about 0.2-0.4 s for one such
  frame on this machine, so the arena (floor, walls, LEDs, reference markers) is rendered
  with it once and each frame is that picture with every robot's marker warped onto the
  projected corners of its core's lid (`sim.render.paste_marker`, the same as in full renders;
  `full_render_every` re-renders the whole scene every n-th frame).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from arena.floor_plan import ARENA_SIZE_M
from arena.vision.calibration import Calibration, ReferenceMarker
from arena.vision.floor_calibration import calibrate_floor
from arena.vision.pose_filter import Fix
from arena.vision.sources import Frame
from arena.vision.tracker import Tracker
from sim.life.arena import ArenaClient
from sim.media.render import (
    Image,
    Pinhole,
    marker_image,
    overhead_camera,
    overhead_frame,
    paste_marker,
)
from sim.world.scene import World

GROUND_TRUTH_HZ = 25.0
CAMERA_HZ = 5.0
CAMERA_SIZE = (640, 480)
REFERENCE_SIZE_M = 0.10
REFERENCE_INSET_M = 0.25
FIRST_REFERENCE_ID = 40
PUSH_EVERY_S = 1.0


def reference_markers() -> tuple[ReferenceMarker, ...]:
    """Four floor reference markers, 0.25 m in from each corner of the arena."""
    w, h, d = ARENA_SIZE_M[0], ARENA_SIZE_M[1], REFERENCE_INSET_M
    places = ((d, d), (w - d, d), (w - d, h - d), (d, h - d))
    return tuple(ReferenceMarker(FIRST_REFERENCE_ID + i, x, y) for i, (x, y) in enumerate(places))


def paste_reference(frame: Image, reference: ReferenceMarker, camera: Pinhole) -> None:
    """Draw a flat reference marker (100 mm black square, top edge towards floor +y), in place."""
    px = 285
    image = marker_image(reference.marker, px)
    columns = np.nonzero((image[:, :, 0] < 128).any(axis=0))[0]
    black_px = int(columns[-1] - columns[0] + 1)  # the black square's width in the image
    half = REFERENCE_SIZE_M * px / black_px / 2
    x, y, z = reference.x, reference.y, 0.001
    corners = np.array(
        [
            [x - half, y + half, z],
            [x + half, y + half, z],
            [x + half, y - half, z],
            [x - half, y - half, z],
        ]
    )
    n = image.shape[0] - 1
    source = np.array([[0, 0], [n, 0], [n, n], [0, n]], np.float32)
    target = camera.project(corners).astype(np.float32)
    warp = cv2.getPerspectiveTransform(source, target)
    size = (frame.shape[1], frame.shape[0])
    warped = cv2.warpPerspective(image, warp, size, flags=cv2.INTER_LINEAR)
    mask = cv2.warpPerspective(np.full(image.shape[:2], 255, np.uint8), warp, size)
    frame[mask > 127] = warped[mask > 127]


class GroundTruthFeed:
    """True core poses at 25 Hz, pushed to the arena in batches."""

    def __init__(self, world: World, arena: ArenaClient) -> None:
        self.world = world
        self.arena = arena
        self.every = max(1, round(world.settings.control_hz / GROUND_TRUTH_HZ))
        self.pending: list[Fix] = []
        self._last_push = -math.inf
        self.frames = 0

    def observe(self) -> None:
        """Called after every physics tick: sample the robots when due, push every second."""
        world = self.world
        if world.ticks % self.every == 0:
            t = world.time
            self.pending.extend(robot.fix(t) for robot in world.robots)
            self.frames += 1
        if world.time - self._last_push >= PUSH_EVERY_S:
            self.flush()

    def flush(self) -> None:
        """Push what was collected."""
        self.arena.push_fixes(self.pending)
        self.pending = []
        self._last_push = self.world.time


class CameraFeed(GroundTruthFeed):
    """Overhead frames through the arena's ArUco tracker (see the module docstring)."""

    def __init__(self, world: World, arena: ArenaClient, full_render_every: int = 0) -> None:
        super().__init__(world, arena)
        self.every = max(1, round(world.settings.control_hz / CAMERA_HZ))
        self.camera = overhead_camera(world, *CAMERA_SIZE)
        self.full_render_every = full_render_every
        self.background = self._render_background()
        # The tracker reads BGR, as from a webcam; the markers are black and white, so they
        # are pasted straight onto a BGR copy of the background.
        self.background_bgr = np.ascontiguousarray(self.background[:, :, ::-1])
        self.calibration = self._calibrate()
        self.tracker = Tracker(self.calibration)
        self.detected = 0
        self.expected = 0

    def _render_background(self) -> Image:
        robots = list(self.world.robots)
        frame, _ = overhead_frame(self.world, self.camera)
        if robots:
            raise ValueError("CameraFeed: make the camera feed before adding robots")
        for reference in reference_markers():
            paste_reference(frame, reference, self.camera)
        return frame

    def _calibrate(self) -> Calibration:
        return calibrate_floor(
            self.background_bgr,
            reference_markers(),
            REFERENCE_SIZE_M,
            camera_height=self.camera.position[2],
        )

    def frame_bgr(self) -> Image:
        """The current overhead frame as the tracker reads it (BGR)."""
        if self.full_render_every > 0 and self.frames % self.full_render_every == 0:
            frame, _ = overhead_frame(self.world, self.camera)
            for reference in reference_markers():
                paste_reference(frame, reference, self.camera)
            return np.ascontiguousarray(frame[:, :, ::-1])
        frame = self.background_bgr.copy()
        for robot in self.world.robots:
            paste_marker(frame, robot, self.camera)
        return frame

    def observe(self) -> None:
        """Called after every physics tick: a frame through the tracker when one is due."""
        world = self.world
        if world.ticks % self.every == 0:
            result = self.tracker.process(Frame(self.frames, world.time, self.frame_bgr()))
            self.pending.extend(result.fixes)
            self.frames += 1
            self.detected += len(result.poses)
            self.expected += len(world.robots)
        if world.time - self._last_push >= PUSH_EVERY_S:
            self.flush()

    @property
    def detection_rate(self) -> float:
        """Share of robot sightings the detector found (1.0 before any frame)."""
        return self.detected / self.expected if self.expected else 1.0
