"""Synthetic overhead-camera frames with known marker poses, for tests and benchmarks.

The scene is the thesis arena (FACTS §1): a pinhole camera 2.5 m above a 3.0 x 2.2 m grey
carpet, looking down; floor frame x right and y up as seen from above (z up, right-handed).
A frame is drawn on an undistorted canvas (pinhole projection of every marker's corners),
then passed through the lens distortion, blur, uneven light and sensor noise.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from arena.vision.board import BoardSpec
from arena.vision.markers import marker_dictionary, marker_modules, square_corners
from hardware.cad.dims import MARKER_SIDE, MM_PER_M, REFERENCE_MARKER_IDS

ARENA_SIZE = (3.0, 2.2)
CAMERA_HEIGHT = 2.5

FloatImage = NDArray[np.float32]


@dataclass(frozen=True)
class SyntheticCamera:
    """A pinhole camera with radial distortion; pose = position (m) and small tilts (rad)."""

    width: int = 1920
    height: int = 1080
    focal_px: float = 1125.0
    k1: float = -0.08
    k2: float = 0.01
    position: tuple[float, float, float] = (ARENA_SIZE[0] / 2, ARENA_SIZE[1] / 2, CAMERA_HEIGHT)
    yaw: float = 0.0
    tilt_x: float = 0.0
    tilt_y: float = 0.0

    def matrix(self) -> NDArray[np.float64]:
        """The intrinsic matrix (principal point at the image centre)."""
        cx, cy = (self.width - 1) / 2, (self.height - 1) / 2
        return np.array([[self.focal_px, 0, cx], [0, self.focal_px, cy], [0, 0, 1]], float)

    def distortion(self) -> NDArray[np.float64]:
        """OpenCV's distortion vector (k1, k2, p1, p2, k3)."""
        return np.array([self.k1, self.k2, 0.0, 0.0, 0.0])

    def rotation(self) -> NDArray[np.float64]:
        """World-to-camera rotation: looking down, image x along floor +x, image y along -y."""
        down = np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]])
        tilt, _ = cv2.Rodrigues(np.array([self.tilt_x, self.tilt_y, 0.0]))
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        yaw = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
        rotation: NDArray[np.float64] = tilt @ down @ yaw
        return rotation

    def translation(self) -> NDArray[np.float64]:
        """World-to-camera translation."""
        translation: NDArray[np.float64] = -self.rotation() @ np.array(self.position, float)
        return translation

    def project(self, points: NDArray[np.float64], distorted: bool = True) -> NDArray[np.float64]:
        """Pixel coordinates of world points (N x 3), with or without the lens distortion."""
        rvec, _ = cv2.Rodrigues(self.rotation())
        dist = self.distortion() if distorted else np.zeros(5)
        pixels, _ = cv2.projectPoints(
            points.reshape(-1, 1, 3), rvec, self.translation(), self.matrix(), dist
        )
        return np.asarray(pixels, np.float64).reshape(-1, 2)


@dataclass(frozen=True)
class MarkerPose:
    """A marker's true pose: centre on the floor (m), heading (rad), height above floor, size."""

    marker: int
    x: float
    y: float
    heading: float
    height: float = 0.0
    size: float = MARKER_SIDE / MM_PER_M

    def corners(self, border_modules: float = 0.0, modules: int = 6) -> NDArray[np.float64]:
        """World corners in OpenCV order (top-left first), `border_modules` of white around."""
        side = self.size * (modules + 2 * border_modules) / modules
        flat = square_corners(self.x, self.y, self.heading, side)
        return np.hstack([flat, np.full((4, 1), self.height)])


@dataclass(frozen=True)
class SceneStyle:
    """How a frame looks: optics, light, sensor noise and the floor's texture (grey levels)."""

    blur_sigma_px: float = 0.9
    noise_sigma: float = 3.0
    vignetting: float = 0.30
    gradient: float = 0.25
    carpet_grey: float = 125.0
    carpet_contrast: float = 14.0
    surround_grey: float = 80.0
    border_modules: float = 1.0
    core_size: float = 0.100
    core_grey: float = 70.0
    white: float = 225.0
    black: float = 25.0


@dataclass(frozen=True)
class SyntheticFrame:
    """A rendered frame (BGR uint8) and the true poses of its robots and reference markers."""

    image: NDArray[np.uint8]
    robots: tuple[MarkerPose, ...]
    references: tuple[MarkerPose, ...]


def default_references(size: float = 0.10) -> tuple[MarkerPose, ...]:
    """The four floor reference markers near the arena's corners, top edges toward +y."""
    w, h = ARENA_SIZE
    spots = [(0.15, 0.15), (w - 0.15, 0.15), (w - 0.15, h - 0.15), (0.15, h - 0.15)]
    return tuple(
        MarkerPose(marker, x, y, math.pi / 2, 0.0, size)
        for marker, (x, y) in zip(REFERENCE_MARKER_IDS, spots, strict=True)
    )


def random_robot_poses(
    rng: np.random.Generator,
    count: int,
    ids: Sequence[int] = tuple(range(10)),
    height: float = 0.055,
    size: float = MARKER_SIDE / MM_PER_M,
    spacing: float = 0.2,
    margin: float = 0.1,
    keep_out: Sequence[MarkerPose] = (),
) -> tuple[MarkerPose, ...]:
    """Up to `count` robots at random non-overlapping spots and headings across the arena."""
    poses: list[MarkerPose] = []
    taken = [(p.x, p.y) for p in keep_out]
    for marker in ids[:count]:
        for _ in range(1000):
            x = float(rng.uniform(margin, ARENA_SIZE[0] - margin))
            y = float(rng.uniform(margin, ARENA_SIZE[1] - margin))
            if all(math.hypot(x - a, y - b) > spacing for a, b in taken):
                break
        else:
            raise ValueError(f"no room for {count} robots {spacing} m apart")
        taken.append((x, y))
        poses.append(MarkerPose(marker, x, y, float(rng.uniform(-math.pi, math.pi)), height, size))
    return tuple(poses)


@dataclass
class FrameRenderer:
    """Draws arena frames through a synthetic camera; the carpet and lens maps are built once."""

    camera: SyntheticCamera = field(default_factory=SyntheticCamera)
    style: SceneStyle = field(default_factory=SceneStyle)
    references: tuple[MarkerPose, ...] = field(default_factory=default_references)
    dictionary: str = "DICT_4X4_50"
    seed: int = 0

    def __post_init__(self) -> None:
        self._dict = marker_dictionary(self.dictionary)
        self._modules = marker_modules(self.dictionary)
        self._patches: dict[tuple[int, int], FloatImage] = {}
        self._build_lens_maps()
        self._background = self._draw_background(np.random.default_rng(self.seed))
        for ref in self.references:
            self._draw_marker(self._background, ref, with_core=False)
        self._gain = self._light_gain()

    def render(
        self, robots: Iterable[MarkerPose], rng: np.random.Generator | None = None
    ) -> SyntheticFrame:
        """A frame with these robots on top of the static scene (noise drawn from rng)."""
        rng = rng if rng is not None else np.random.default_rng(self.seed + 1)
        poses = tuple(robots)
        canvas = self._background.copy()
        for pose in poses:
            self._draw_marker(canvas, pose, with_core=True)
        return SyntheticFrame(self.finish(canvas, rng), poses, self.references)

    def finish(self, canvas: FloatImage, rng: np.random.Generator) -> NDArray[np.uint8]:
        """Lens distortion, blur, uneven light and noise applied to an undistorted canvas."""
        image = cv2.remap(canvas, self._map_x, self._map_y, cv2.INTER_LINEAR)
        if self.style.blur_sigma_px > 0:
            image = cv2.GaussianBlur(image, (0, 0), self.style.blur_sigma_px)
        image = np.asarray(image, np.float32) * self._gain
        if self.style.noise_sigma > 0:
            image += rng.standard_normal(image.shape, dtype=np.float32) * self.style.noise_sigma
        grey = np.clip(image, 0, 255).astype(np.uint8)
        return np.asarray(cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR), np.uint8)

    def canvas_homography(self, plane_to_world: NDArray[np.float64]) -> NDArray[np.float64]:
        """Homography from plane pixels (u, v) to canvas pixels; world = A @ (u, v, 1)."""
        extrinsic = np.hstack([self.camera.rotation(), self.camera.translation()[:, None]])
        lifted = np.vstack([plane_to_world, [0.0, 0.0, 1.0]])
        homography: NDArray[np.float64] = self._canvas_matrix @ extrinsic @ lifted
        return homography

    def render_plane(
        self,
        texture: FloatImage,
        plane_to_world: NDArray[np.float64],
        background: float,
        rng: np.random.Generator,
    ) -> NDArray[np.uint8]:
        """A frame of a flat texture (e.g. a calibration board) posed in front of the camera."""
        homography = self.canvas_homography(plane_to_world)
        shape = self._canvas_shape
        canvas = cv2.warpPerspective(
            texture,
            homography,
            (shape[1], shape[0]),
            flags=cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_CONSTANT,
            borderValue=background,
        )
        return self.finish(np.asarray(canvas, np.float32), rng)

    def blank_canvas(self, grey: float) -> FloatImage:
        """An undistorted canvas filled with one grey level."""
        return np.full(self._canvas_shape, grey, np.float32)

    def _build_lens_maps(self) -> None:
        """For each output pixel, its undistorted canvas position (the canvas covers all)."""
        cam = self.camera
        u, v = np.meshgrid(
            np.arange(cam.width, dtype=np.float64), np.arange(cam.height, dtype=np.float64)
        )
        pixels = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
        ideal = cv2.undistortPoints(pixels, cam.matrix(), cam.distortion(), P=cam.matrix())
        ideal = ideal.reshape(cam.height, cam.width, 2)
        low = np.floor(ideal.reshape(-1, 2).min(axis=0)) - 4
        high = np.ceil(ideal.reshape(-1, 2).max(axis=0)) + 4
        self._offset = low
        self._canvas_shape = (int(high[1] - low[1]), int(high[0] - low[0]))
        self._map_x = (ideal[..., 0] - low[0]).astype(np.float32)
        self._map_y = (ideal[..., 1] - low[1]).astype(np.float32)
        shift = np.array([[1, 0, -low[0]], [0, 1, -low[1]], [0, 0, 1.0]])
        self._canvas_matrix = shift @ cam.matrix()

    def _to_canvas(self, world: NDArray[np.float64]) -> NDArray[np.float64]:
        """Undistorted canvas pixels of world points (N x 3)."""
        cam = world @ self.camera.rotation().T + self.camera.translation()
        pixels = cam @ self._canvas_matrix.T
        result: NDArray[np.float64] = pixels[:, :2] / pixels[:, 2:3]
        return result

    def _draw_background(self, rng: np.random.Generator) -> FloatImage:
        """Surround, then the carpet (fine fibres plus soft blotches) over the arena."""
        style = self.style
        shape = self._canvas_shape
        fibres = cv2.GaussianBlur(rng.standard_normal(shape, dtype=np.float32), (0, 0), 1.2)
        small = rng.standard_normal((shape[0] // 32 + 2, shape[1] // 32 + 2), dtype=np.float32)
        blotches = cv2.resize(small, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)
        carpet = style.carpet_grey + style.carpet_contrast * (2.0 * fibres + 0.4 * blotches)
        canvas = self.blank_canvas(style.surround_grey)
        w, h = ARENA_SIZE
        floor = self._to_canvas(np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0.0]]))
        mask = np.zeros(shape, np.uint8)
        cv2.fillConvexPoly(mask, np.round(floor * 16).astype(np.int32), 255, cv2.LINE_AA, 4)
        alpha = mask.astype(np.float32) / 255
        return np.asarray(canvas * (1 - alpha) + carpet * alpha, np.float32)

    def _light_gain(self) -> FloatImage:
        """Vignetting (radial fall-off) times a linear gradient across the image."""
        cam, style = self.camera, self.style
        u, v = np.meshgrid(
            np.linspace(-1, 1, cam.width, dtype=np.float32),
            np.linspace(-1, 1, cam.height, dtype=np.float32),
        )
        aspect = cam.height / cam.width
        radius2 = (u**2 + (v * aspect) ** 2) / (1 + aspect**2)
        gain = (1 - style.vignetting * radius2) * (1 + style.gradient * 0.5 * (u + v) / 2)
        return np.asarray(gain, np.float32)

    def _patch(self, marker: int, module_px: int) -> FloatImage:
        """The marker with its white border, antialiased, at `module_px` pixels per module."""
        key = (marker, module_px)
        if key not in self._patches:
            style = self.style
            side = self._modules * module_px
            bits = cv2.aruco.generateImageMarker(self._dict, marker, side, borderBits=1)
            border = round(style.border_modules * module_px)
            bits = cv2.copyMakeBorder(
                bits, border, border, border, border, cv2.BORDER_CONSTANT, value=255
            )
            grey = style.black + (style.white - style.black) * (bits.astype(np.float32) / 255)
            soft = cv2.GaussianBlur(grey, (0, 0), 0.5 * module_px / 4)
            self._patches[key] = np.asarray(soft, np.float32)
        return self._patches[key]

    def _draw_marker(self, canvas: FloatImage, pose: MarkerPose, with_core: bool) -> None:
        """Warp a marker (and the robot's core top under it) onto the canvas."""
        if with_core:
            core = MarkerPose(
                pose.marker, pose.x, pose.y, pose.heading, pose.height, self.style.core_size
            )
            self._fill_quad(canvas, core.corners(), self.style.core_grey)
        quad = self._to_canvas(pose.corners(self.style.border_modules, self._modules))
        module = math.dist(quad[0], quad[1]) / (self._modules + 2 * self.style.border_modules)
        patch = self._patch(pose.marker, max(4, math.ceil(2 * module)))
        n = patch.shape[0]
        src = np.array([[-0.5, -0.5], [n - 0.5, -0.5], [n - 0.5, n - 0.5], [-0.5, n - 0.5]])
        self._warp_into(canvas, patch, src, quad)

    def _fill_quad(self, canvas: FloatImage, world: NDArray[np.float64], grey: float) -> None:
        """Fill the canvas quadrilateral of four world points with one grey level."""
        quad = self._to_canvas(world)
        patch = np.full((8, 8), grey, np.float32)
        src = np.array([[-0.5, -0.5], [7.5, -0.5], [7.5, 7.5], [-0.5, 7.5]])
        self._warp_into(canvas, patch, src, quad)

    @staticmethod
    def _warp_into(
        canvas: FloatImage,
        patch: FloatImage,
        src: NDArray[np.float64],
        quad: NDArray[np.float64],
    ) -> None:
        """Warp a patch onto a canvas quadrilateral, touching only its bounding box."""
        x0, y0 = np.floor(quad.min(axis=0)).astype(int) - 2
        x1, y1 = np.ceil(quad.max(axis=0)).astype(int) + 3
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, canvas.shape[1]), min(y1, canvas.shape[0])
        if x1 <= x0 or y1 <= y0:
            return
        local = (quad - [x0, y0]).astype(np.float32)
        homography = cv2.getPerspectiveTransform(src.astype(np.float32), local)
        size = (int(x1 - x0), int(y1 - y0))
        warped = cv2.warpPerspective(
            patch, homography, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
        )
        cover = cv2.warpPerspective(np.ones_like(patch), homography, size, flags=cv2.INTER_LINEAR)
        roi = canvas[y0:y1, x0:x1]
        roi[...] = roi * (1 - cover) + warped * cover


def render_board_views(
    renderer: FrameRenderer,
    board: BoardSpec,
    rng: np.random.Generator,
    count: int = 6,
    distance: float = 0.7,
    pixels_per_square: int = 60,
) -> list[NDArray[np.uint8]]:
    """Views of a ChArUco board held under the camera at varied tilts, turns and offsets."""
    image = board.image(pixels_per_square)
    texture = image.astype(np.float32) * 0.8 + 20
    width, height = board.size_m()
    scale = width / image.shape[1]
    cx, cy, cz = renderer.camera.position
    views = []
    for _ in range(count):
        tilt = rng.uniform(-0.5, 0.5, size=2)
        turn = rng.uniform(-0.4, 0.4)
        rotation, _ = cv2.Rodrigues(np.array([tilt[0], tilt[1], turn]))
        # board x along floor +x, board y (down its image) along floor -y, facing up
        axes = rotation @ np.array([[1.0, 0.0], [0.0, -1.0], [0.0, 0.0]])
        offset = rng.uniform(-0.35, 0.35, size=2) * distance
        centre = np.array([cx + offset[0], cy + offset[1], cz - distance])
        origin = centre - axes @ np.array([width / 2, height / 2])
        plane = np.hstack([axes * scale, (origin + axes @ np.array([scale, scale]) / 2)[:, None]])
        views.append(renderer.render_plane(texture, plane, 200.0, rng))
    return views
