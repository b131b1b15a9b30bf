"""Camera calibration: its model and file, lens intrinsics from ChArUco views.

The floor frame (arena.vision.floor_calibration) is a homography from undistorted frame
pixels to floor metres, fitted to all four corners of each reference marker. Reference
markers lie flat and axis-aligned (their top edges along +x, +y, -x or -y); which of the
four each one faces is read off a first fit through the marker centres, so they may be laid
in any of those orientations. The camera's height and nadir (needed for the marker-height
correction) come from the camera pose (solvePnP on the same corners) when the intrinsics are
known; otherwise the height is given (2.5 m by default, the thesis arena) and the nadir is
taken under the image centre (a camera looking straight down).

The calibration file is JSON: {"format": "arena-calibration", "version": 1, ...}.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from arena.vision.board import BoardSpec
from arena.vision.markers import (
    DEFAULT_DICTIONARY,
    marker_dictionary,
)

FORMAT = "arena-calibration"
VERSION = 1
DEFAULT_CAMERA_HEIGHT = 2.5
MIN_REFERENCES = 3  # each one checked by the others' fit
# A reference the others place farther than this from its position is suspect (with only 3,
# two markers' affine fit extrapolates across the arena: a few cm even when all are right).
RESIDUAL_WARN_M = 0.02
RESIDUAL_WARN_THREE_M = 0.05
HEIGHT_WARN = 0.05  # implied vs given camera height
LENS_MODELS = ("pinhole", "fisheye")
Points = NDArray[np.float64]


class CalibrationError(ValueError):
    """A calibration that cannot be made or read; the message names the file or input."""


@dataclass(frozen=True)
class LensModel:
    """Lens intrinsics: model, 3x3 matrix, distortion coefficients and the fit's RMS (px)."""

    model: str
    matrix: tuple[tuple[float, ...], ...]
    distortion: tuple[float, ...]
    rms_px: float
    views: int

    def camera_matrix(self) -> Points:
        """The intrinsic matrix as an array."""
        return np.array(self.matrix, float)

    def undistort(self, pixels: Points) -> Points:
        """Frame pixels (N x 2) to undistorted pixels of the same camera matrix."""
        k = self.camera_matrix()
        points = np.asarray(pixels, float).reshape(-1, 1, 2)
        dist = np.array(self.distortion, float)
        if self.model == "fisheye":
            out = cv2.fisheye.undistortPoints(points, k, dist, P=k)
        else:
            out = cv2.undistortPoints(points, k, dist, P=k)
        return np.asarray(out, np.float64).reshape(-1, 2)


@dataclass(frozen=True)
class ReferenceMarker:
    """A reference marker's id and where its centre is on the floor (m)."""

    marker: int
    x: float
    y: float


@dataclass(frozen=True)
class ReferenceFit:
    """How a reference marker was read: its facing (rad), mean corner error (m), and checks.

    `residual_m`: how far the marker's centre is from where the other references put it
    (the fit without it): a wrong position for this marker shows here, not in `error_m`,
    which the homography can absorb. `implied_height_m`: the camera height its apparent size
    implies (with a lens calibration: focal length x marker size / side in pixels).
    """

    marker: int
    x: float
    y: float
    heading: float
    error_m: float
    residual_m: float = 0.0
    implied_height_m: float | None = None


@dataclass(frozen=True)
class FloorFrame:
    """Undistorted pixels -> floor metres, the camera's height and nadir, and the fit's errors."""

    homography: tuple[tuple[float, ...], ...]
    camera_height: float
    nadir: tuple[float, float]
    height_source: str
    marker_size: float
    references: tuple[ReferenceFit, ...]
    rms_m: float
    max_m: float

    def to_floor(self, pixels: Points) -> Points:
        """Undistorted pixels (N x 2) to floor coordinates (N x 2, metres)."""
        h = np.array(self.homography, float)
        out = cv2.perspectiveTransform(np.asarray(pixels, float).reshape(-1, 1, 2), h)
        return np.asarray(out, np.float64).reshape(-1, 2)

    def reference_ids(self) -> frozenset[int]:
        """The ids of the reference markers (not robots)."""
        return frozenset(r.marker for r in self.references)


@dataclass(frozen=True)
class Calibration:
    """What tracking needs: frame size, dictionary, lens (optional) and floor frame."""

    image_size: tuple[int, int]
    dictionary: str = DEFAULT_DICTIONARY
    lens: LensModel | None = None
    floor: FloorFrame | None = None

    def require_floor(self) -> FloorFrame:
        """The floor frame, or a CalibrationError saying how to make one."""
        if self.floor is None:
            raise CalibrationError(
                "calibration has no floor frame: run `tol-arena calibrate floor` first"
            )
        return self.floor

    def to_json(self) -> dict[str, Any]:
        """The calibration file's content."""
        data: dict[str, Any] = {
            "format": FORMAT,
            "version": VERSION,
            "image_size": list(self.image_size),
            "dictionary": self.dictionary,
            "lens": None,
            "floor": None,
        }
        if self.lens is not None:
            lens = self.lens
            data["lens"] = {
                "model": lens.model,
                "matrix": [list(r) for r in lens.matrix],
                "distortion": list(lens.distortion),
                "rms_px": lens.rms_px,
                "views": lens.views,
            }
        if self.floor is not None:
            floor = self.floor
            data["floor"] = {
                "homography": [list(r) for r in floor.homography],
                "camera_height_m": floor.camera_height,
                "nadir_m": list(floor.nadir),
                "height_source": floor.height_source,
                "marker_size_m": floor.marker_size,
                "reprojection_rms_m": floor.rms_m,
                "reprojection_max_m": floor.max_m,
                "references": [
                    {
                        "marker": r.marker,
                        "x": r.x,
                        "y": r.y,
                        "heading_rad": r.heading,
                        "error_m": r.error_m,
                        "residual_m": r.residual_m,
                        "implied_height_m": r.implied_height_m,
                    }
                    for r in floor.references
                ],
            }
        return data

    def save(self, path: Path) -> None:
        """Write the calibration file (JSON)."""
        path.write_text(json.dumps(self.to_json(), indent=2) + "\n", encoding="utf-8")


def load_calibration(path: Path) -> Calibration:
    """Read a calibration file; CalibrationError names the file and the bad field."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise CalibrationError(f"{path}: cannot read: {exc.strerror}") from exc
    except json.JSONDecodeError as exc:
        raise CalibrationError(f"{path}:{exc.lineno}: not JSON: {exc.msg}") from exc
    try:
        return calibration_from_json(data)
    except (KeyError, TypeError, ValueError) as exc:
        detail = f"missing field {exc}" if isinstance(exc, KeyError) else str(exc)
        raise CalibrationError(f"{path}: {detail}") from exc


def calibration_from_json(data: Any) -> Calibration:
    """Parse a calibration file's content (KeyError/TypeError/ValueError on bad fields)."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"not an {FORMAT} file")
    if data["version"] != VERSION:
        raise ValueError(f"version {data['version']} is not supported (this is {VERSION})")
    width, height = (int(v) for v in data["image_size"])
    dictionary = str(data["dictionary"])
    marker_dictionary(dictionary)
    lens = None
    if data["lens"] is not None:
        raw = data["lens"]
        if raw["model"] not in LENS_MODELS:
            raise ValueError(f"lens.model must be one of {LENS_MODELS}")
        lens = LensModel(
            model=raw["model"],
            matrix=_matrix(raw["matrix"], "lens.matrix"),
            distortion=tuple(float(v) for v in raw["distortion"]),
            rms_px=float(raw["rms_px"]),
            views=int(raw["views"]),
        )
    floor = None
    if data["floor"] is not None:
        raw = data["floor"]
        nadir_x, nadir_y = (float(v) for v in raw["nadir_m"])
        floor = FloorFrame(
            homography=_matrix(raw["homography"], "floor.homography"),
            camera_height=float(raw["camera_height_m"]),
            nadir=(nadir_x, nadir_y),
            height_source=str(raw["height_source"]),
            marker_size=float(raw["marker_size_m"]),
            references=tuple(
                ReferenceFit(
                    int(r["marker"]),
                    float(r["x"]),
                    float(r["y"]),
                    float(r["heading_rad"]),
                    float(r["error_m"]),
                    float(r.get("residual_m", 0.0)),
                    None if r.get("implied_height_m") is None else float(r["implied_height_m"]),
                )
                for r in raw["references"]
            ),
            rms_m=float(raw["reprojection_rms_m"]),
            max_m=float(raw["reprojection_max_m"]),
        )
        if floor.camera_height <= 0:
            raise ValueError("floor.camera_height_m must be positive")
    return Calibration((width, height), dictionary, lens, floor)


def _matrix(rows: Any, name: str) -> tuple[tuple[float, ...], ...]:
    """A 3x3 matrix of floats from nested lists."""
    matrix = tuple(tuple(float(v) for v in row) for row in rows)
    if len(matrix) != 3 or any(len(r) != 3 for r in matrix):
        raise ValueError(f"{name} must be 3x3")
    return matrix


def _grey(image: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """A grey view of a BGR or grey image."""
    if image.ndim == 2:
        return image
    return np.asarray(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), np.uint8)


def calibrate_camera(
    images: Sequence[NDArray[np.uint8]],
    board: BoardSpec,
    model: str = "pinhole",
    names: Sequence[str] | None = None,
) -> LensModel:
    """Lens intrinsics from views of a ChArUco board (pinhole k1 k2 p1 p2, or fisheye)."""
    if model not in LENS_MODELS:
        raise CalibrationError(f"lens model must be one of {LENS_MODELS}, not {model!r}")
    if not images:
        raise CalibrationError("no board images given")
    names = names or [f"image {i}" for i in range(len(images))]
    charuco = board.make()
    detector = cv2.aruco.CharucoDetector(charuco)
    size = images[0].shape[1], images[0].shape[0]
    objects: list[Points] = []
    pixels: list[Points] = []
    for image, name in zip(images, names, strict=True):
        if (image.shape[1], image.shape[0]) != size:
            raise CalibrationError(
                f"{name}: size {image.shape[1]}x{image.shape[0]} differs "
                f"from the first image's {size[0]}x{size[1]}"
            )
        corners, ids, _, _ = detector.detectBoard(_grey(image))
        if ids is None or len(ids) < 6:
            continue
        obj, img = charuco.matchImagePoints(list(corners), ids)
        objects.append(obj.reshape(-1, 1, 3).astype(np.float64))
        pixels.append(img.reshape(-1, 1, 2).astype(np.float64))
    if len(objects) < 3:
        raise CalibrationError(
            f"the board was found in {len(objects)} of {len(images)} images; at least 3 needed"
        )
    try:
        if model == "fisheye":
            flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
            rms, k, dist, _, _ = cv2.fisheye.calibrate(
                objects, pixels, size, np.eye(3), np.zeros(4), flags=flags
            )
        else:
            rms, k, dist, _, _ = cv2.calibrateCamera(
                [o.astype(np.float32) for o in objects],
                [p.astype(np.float32) for p in pixels],
                size,
                None,
                None,
                flags=cv2.CALIB_FIX_K3,
            )
    except cv2.error as exc:
        raise CalibrationError(f"the {model} calibration did not converge: {exc.err}") from exc
    matrix = tuple(tuple(float(v) for v in row) for row in k)
    return LensModel(model, matrix, tuple(float(v) for v in dist.ravel()), float(rms), len(objects))
