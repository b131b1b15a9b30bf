"""Pictures of a world: overhead tracking-camera frames with ArUco markers, and gait videos.

Overhead frames: PyBullet's TINY_RENDERER (no GPU, works headless) draws the scene from a
pinhole camera 2.5 m above the floor looking straight down (image x along floor +x, image
y along floor -y, like arena/vision's synthetic camera); the renderer cannot texture a box
with a marker, so each robot's marker (DICT_4X4_50, its `marker` id, 70 mm black square on
80 mm white paper: hardware.cad.dims's MARKER_SIDE and MARKER_PAPER; top edge towards the
core's +x, i.e. the Fix heading) is then pasted at the projected corners of its core's lid
with OpenCV's warpPerspective. The pinhole model is returned with the frame, so a tracker
can be calibrated exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from arena.floor_plan import ARENA_SIZE_M
from arena.vision.calibration import Calibration, FloorFrame
from arena.vision.markers import DEFAULT_DICTIONARY, marker_dictionary, marker_modules
from hardware.cad.dims import MARKER_PAPER, MARKER_SIDE, MM_PER_M
from sim.world.robot import SimRobot
from sim.world.scene import World

CAMERA_HEIGHT_M = 2.5
MARKER_SIZE_M = MARKER_SIDE / MM_PER_M  # the printed lid marker (hardware.cad.dims)
MARKER_BORDER_M = MARKER_PAPER / MM_PER_M
NEAR_M, FAR_M = 0.1, 10.0

Image = NDArray[np.uint8]


@dataclass(frozen=True)
class Pinhole:
    """An overhead pinhole camera: focal length (px), image size, position (m)."""

    width: int
    height: int
    focal_px: float
    position: tuple[float, float, float]

    def matrix(self) -> NDArray[np.float64]:
        """Intrinsic matrix."""
        cx, cy = (self.width - 1) / 2, (self.height - 1) / 2
        return np.array([[self.focal_px, 0, cx], [0, self.focal_px, cy], [0, 0, 1.0]])

    def project(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Pixel coordinates (n x 2) of world points (n x 3)."""
        p = np.atleast_2d(points)
        depth = self.position[2] - p[:, 2]
        u = (p[:, 0] - self.position[0]) * self.focal_px / depth + (self.width - 1) / 2
        v = -(p[:, 1] - self.position[1]) * self.focal_px / depth + (self.height - 1) / 2
        return np.stack([u, v], axis=1)

    def floor_point(self, u: float, v: float, z: float = 0.0) -> tuple[float, float]:
        """The world (x, y) at height z seen at pixel (u, v)."""
        depth = self.position[2] - z
        x = (u - (self.width - 1) / 2) * depth / self.focal_px + self.position[0]
        y = -(v - (self.height - 1) / 2) * depth / self.focal_px + self.position[1]
        return x, y


def exact_calibration(camera: Pinhole, dictionary: str = DEFAULT_DICTIONARY) -> Calibration:
    """What a perfect arena calibration of this camera gives (no lens distortion to undo)."""
    depth = camera.position[2]
    scale = depth / camera.focal_px
    cu, cv = (camera.width - 1) / 2, (camera.height - 1) / 2
    x0, y0 = camera.position[0], camera.position[1]
    homography = ((scale, 0.0, x0 - cu * scale), (0.0, -scale, y0 + cv * scale), (0.0, 0.0, 1.0))
    floor = FloorFrame(homography, depth, (x0, y0), "simulated camera", MARKER_SIZE_M, (), 0.0, 0.0)
    return Calibration((camera.width, camera.height), dictionary, None, floor)


def overhead_camera(world: World, width: int = 1280, height: int = 960) -> Pinhole:
    """A camera that sees the whole arena (or 3 x 2.2 m around the origin on the plane)."""
    span_x, span_y = ARENA_SIZE_M
    centre = (span_x / 2, span_y / 2) if world.arena else (0.0, 0.0)
    focal = min(width / (span_x * 1.08), height / (span_y * 1.08)) * CAMERA_HEIGHT_M
    return Pinhole(width, height, focal, (centre[0], centre[1], CAMERA_HEIGHT_M))


def _render(
    world: World,
    eye: tuple[float, float, float],
    target: tuple[float, float, float],
    up: tuple[float, float, float],
    fov_deg: float,
    width: int,
    height: int,
) -> Image:
    view = pb.computeViewMatrix(eye, target, up, physicsClientId=world.client)
    projection = pb.computeProjectionMatrixFOV(
        fov_deg, width / height, NEAR_M, FAR_M, physicsClientId=world.client
    )
    _, _, rgba, _, _ = pb.getCameraImage(
        width,
        height,
        view,
        projection,
        renderer=pb.ER_TINY_RENDERER,
        shadow=0,
        physicsClientId=world.client,
    )
    pixels = np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))
    return np.ascontiguousarray(pixels[:, :, :3])


def marker_image(marker: int, px: int = 300, dictionary: str = DEFAULT_DICTIONARY) -> Image:
    """The marker with its white border as printed for a lid (RGB, square; black and white,
    so it reads the same as BGR). A fresh array: the caller may draw on it."""
    return _marker_image(marker, px, dictionary).copy()


@lru_cache(maxsize=64)
def _marker_image(marker: int, px: int, dictionary: str) -> Image:
    """marker_image, made once per marker (read only)."""
    modules = marker_modules(dictionary)
    inner = round(px * MARKER_SIZE_M / MARKER_BORDER_M / modules) * modules
    black = cv2.aruco.generateImageMarker(marker_dictionary(dictionary), marker, inner)
    canvas = np.full((px, px), 255, np.uint8)
    offset = (px - inner) // 2
    canvas[offset : offset + inner, offset : offset + inner] = black
    image = np.ascontiguousarray(np.stack([canvas] * 3, axis=2))
    image.flags.writeable = False
    return image


def lid_corners(robot: SimRobot, size: float = MARKER_BORDER_M) -> NDArray[np.float64]:
    """The marker square's 3D corners on the lid, OpenCV order, top edge towards core +x."""
    centre, rotation = robot.core_frame()
    lid = centre + rotation[:, 2] * (robot.layout.links[0].boxes[0].size[2] / 2)
    up, right = rotation[:, 0] * size / 2, -rotation[:, 1] * size / 2
    return np.array([lid - right + up, lid + right + up, lid + right - up, lid - right - up])


def overhead_frame(world: World, camera: Pinhole | None = None) -> tuple[Image, Pinhole]:
    """An overhead frame (RGB) with every robot's marker on its lid, and its camera."""
    cam = camera or overhead_camera(world)
    fov = math.degrees(2 * math.atan((cam.height / 2) / cam.focal_px))
    eye = cam.position
    frame = _render(world, eye, (eye[0], eye[1], 0.0), (0.0, 1.0, 0.0), fov, cam.width, cam.height)
    for robot in world.robots:
        paste_marker(frame, robot, cam)
    return frame, cam


def paste_marker(frame: Image, robot: SimRobot, camera: Pinhole) -> None:
    """Draw a robot's marker into an overhead frame (in place) if its lid faces the camera.

    The frame's channel order does not matter: the marker is black and white."""
    _, rotation = robot.core_frame()
    if rotation[2, 2] < 0.2:
        return
    image = _marker_image(robot.marker, 300, DEFAULT_DICTIONARY)
    n = image.shape[0] - 1
    source = np.array([[0, 0], [n, 0], [n, n], [0, n]], np.float32)
    target = camera.project(lid_corners(robot)).astype(np.float32)
    # Warp into the quad's bounding box only (the rest of the frame is not touched).
    height, width = frame.shape[:2]
    x0 = max(0, math.floor(float(target[:, 0].min())) - 1)
    y0 = max(0, math.floor(float(target[:, 1].min())) - 1)
    x1 = min(width, math.ceil(float(target[:, 0].max())) + 2)
    y1 = min(height, math.ceil(float(target[:, 1].max())) + 2)
    if x1 <= x0 or y1 <= y0:
        return
    shift = np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]])
    warp = shift @ cv2.getPerspectiveTransform(source, target)
    size = (x1 - x0, y1 - y0)
    warped = cv2.warpPerspective(image, warp, size, flags=cv2.INTER_LINEAR)
    mask = cv2.warpPerspective(_white(image.shape[0]), warp, size) > 127
    frame[y0:y1, x0:x1][mask] = warped[mask]


@lru_cache(maxsize=4)
def _white(px: int) -> NDArray[np.uint8]:
    """An all-white square mask (read only)."""
    mask = np.full((px, px), 255, np.uint8)
    mask.flags.writeable = False
    return mask


def chase_frame(world: World, robot: SimRobot, width: int = 640, height: int = 480) -> Image:
    """A three-quarter view that follows a robot (for gait videos)."""
    centre, _ = robot.core_frame()
    target = (float(centre[0]), float(centre[1]), 0.03)
    eye = (target[0] - 0.55, target[1] - 0.75, 0.55)
    return _render(world, eye, target, (0.0, 0.0, 1.0), 45.0, width, height)
