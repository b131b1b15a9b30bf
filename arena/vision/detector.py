"""ArUco marker detection: ids and subpixel corners, fast on large frames.

Detection runs on a frame shrunk so that a marker module is about 3.5 pixels (the size
where ArUco still reads the bits reliably), then the corners are refined with
cv2.cornerSubPix on the full-resolution frame: about three times faster than a
full-frame search at the same corner accuracy. With no expected marker size, the search
is full-frame with CORNER_REFINE_SUBPIX.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from arena.vision.markers import DEFAULT_DICTIONARY, marker_dictionary, marker_modules

DETECTION_MODULE_PX = 3.5  # module size on the shrunk frame
_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01)


@dataclass(frozen=True)
class DetectorSettings:
    """Detector tuning: dictionary, smallest marker side and larger frame side (pixels)."""

    dictionary: str = DEFAULT_DICTIONARY
    marker_px: float | None = None
    image_side: int | None = None
    scale: float | None = None

    def detection_scale(self) -> float:
        """How much the frame is shrunk before the search (1 = full frame)."""
        if self.scale is not None:
            if self.scale < 1:
                raise ValueError(f"detection scale must be >= 1, not {self.scale}")
            return self.scale
        if self.marker_px is None:
            return 1.0
        return max(1.0, self.marker_px / (marker_modules(self.dictionary) * DETECTION_MODULE_PX))

    def refine_half_window(self) -> int:
        """Half-size of the corner refinement window: about half a module, at least 2."""
        if self.marker_px is None:
            return 3
        return max(2, round(0.55 * self.marker_px / marker_modules(self.dictionary)))


@dataclass(frozen=True, eq=False)
class Sighting:
    """A decoded marker: id and its four corners in (distorted) frame pixels, OpenCV order."""

    marker: int
    corners: NDArray[np.float64]


class MarkerDetector:
    """Finds markers in frames (BGR or grey)."""

    def __init__(self, settings: DetectorSettings | None = None) -> None:
        self.settings = settings or DetectorSettings()
        self._scale = self.settings.detection_scale()
        self._half = self.settings.refine_half_window()
        self._detector = cv2.aruco.ArucoDetector(
            marker_dictionary(self.settings.dictionary), self._parameters()
        )

    def _parameters(self) -> cv2.aruco.DetectorParameters:
        """Thresholding window and size limits from the expected marker size."""
        params = cv2.aruco.DetectorParameters()
        marker_px = self.settings.marker_px
        if marker_px is None:
            params.minMarkerPerimeterRate = 0.02  # OpenCV's 0.03 drops 14 px markers at 1920
        else:
            module = marker_px / marker_modules(self.settings.dictionary) / self._scale
            window = max(3, 2 * round(0.75 * module) + 1)
            params.adaptiveThreshWinSizeMin = window
            params.adaptiveThreshWinSizeMax = window
            params.perspectiveRemovePixelPerCell = 8
            if self.settings.image_side:
                side = self.settings.image_side
                params.minMarkerPerimeterRate = 0.5 * 4 * marker_px / side
                params.maxMarkerPerimeterRate = min(4.0, 4.0 * 4 * marker_px / side)
        if self._scale == 1.0:
            params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
            params.cornerRefinementWinSize = self._half
            params.relativeCornerRefinmentWinSize = 1.0
        else:
            params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_NONE
        return params

    def detect(self, image: NDArray[np.uint8]) -> tuple[Sighting, ...]:
        """Every decoded marker in the frame."""
        grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        if self._scale > 1.0:
            small = cv2.resize(
                grey, None, fx=1 / self._scale, fy=1 / self._scale, interpolation=cv2.INTER_AREA
            )
            corners, ids, _ = self._detector.detectMarkers(small)
        else:
            corners, ids, _ = self._detector.detectMarkers(grey)
        if ids is None or len(ids) == 0:
            return ()
        points = np.concatenate([c.reshape(4, 2) for c in corners]).astype(np.float32)
        if self._scale > 1.0:
            sx = grey.shape[1] / small.shape[1]
            sy = grey.shape[0] / small.shape[0]
            points = ((points + 0.5) * np.array([sx, sy], np.float32) - 0.5).astype(np.float32)
            half = self._half
            refined = cv2.cornerSubPix(
                grey, points.reshape(-1, 1, 2), (half, half), (-1, -1), _SUBPIX_CRITERIA
            )
            points = np.asarray(refined, np.float32)
        quads = points.reshape(-1, 4, 2).astype(np.float64)
        return tuple(Sighting(int(i), q) for i, q in zip(ids.ravel(), quads, strict=True))
