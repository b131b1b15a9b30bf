"""A marker's floor pose from its image corners, allowing for its height above the floor.

Floor pose: the four corners are undistorted, mapped through the image-to-floor
homography, and corrected for the marker's height. A point at height h seen by a camera
whose centre is H above the floor lands on the floor where the ray through it does;
similar triangles with the camera's nadir N (the floor point under the camera centre)
give floor(p) = N + (p_xy - N) * H / (H - h), so the marker's true position is
p_xy = N + (floor(p) - N) * (H - h) / H. This scaling about N maps the marker's square
to a square, so its heading is unchanged by the correction. The heading comes from the
mapped square (centre -> middle of the top edge, corner 0 -> corner 1 being the top
edge), counter-clockwise from floor +x. A 2D homography has no pose ambiguity, so there
are no flips (the ambiguity of FACTS §8 belongs to 3D pose from one planar marker).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from arena.vision.calibration import Calibration, FloorFrame, LensModel
from arena.vision.detector import Sighting
from arena.vision.markers import square_heading


@dataclass(frozen=True)
class FloorPose:
    """A marker's measured pose on the floor: centre (m) and heading (rad, CCW from +x)."""

    marker: int
    x: float
    y: float
    heading: float


def expected_marker_px(calibration: Calibration, marker_size: float, marker_height: float) -> float:
    """A marker's side in frame pixels where it looks smallest (an image corner)."""
    floor = calibration.require_floor()
    width, height = calibration.image_size
    corner = np.array(
        [[0.0, 0.0], [width - 1.0, 0.0], [0.0, height - 1.0], [width - 1.0, height - 1.0]]
    )
    centre = np.array([[(width - 1) / 2, (height - 1) / 2]])
    scale = min(
        _pixels_per_metre(floor, calibration.lens, corner),
        _pixels_per_metre(floor, calibration.lens, centre),
    )
    magnification = floor.camera_height / (floor.camera_height - marker_height)
    return marker_size * scale * magnification


def _pixels_per_metre(
    floor: FloorFrame, lens: LensModel | None, pixels: NDArray[np.float64]
) -> float:
    """The smallest floor scale (frame pixels per metre) over these frame points."""
    step = 2.0
    best = math.inf
    for p in pixels:
        probe = np.array([p, p + np.array([step, 0.0]), p + np.array([0.0, step])])
        ground = floor.to_floor(lens.undistort(probe) if lens else probe)
        (ax, ay), (bx, by) = ground[1] - ground[0], ground[2] - ground[0]
        area = abs(float(ax * by - ay * bx))
        best = min(best, step / math.sqrt(area) if area > 0 else math.inf)
    return best


class FloorLocator:
    """Turns sightings into floor poses through a calibration."""

    def __init__(self, calibration: Calibration) -> None:
        self.calibration = calibration
        self._floor = calibration.require_floor()
        self._lens = calibration.lens

    def floor_corners(self, sightings: Sequence[Sighting]) -> NDArray[np.float64]:
        """Every sighting's corners mapped to the floor plane (n x 4 x 2, metres)."""
        if not sightings:
            return np.zeros((0, 4, 2))
        pixels = np.concatenate([s.corners for s in sightings])
        if self._lens is not None:
            pixels = self._lens.undistort(pixels)
        return self._floor.to_floor(pixels).reshape(-1, 4, 2)

    def locate(self, sightings: Sequence[Sighting], marker_height: float) -> tuple[FloorPose, ...]:
        """Floor poses of markers whose top surface is `marker_height` above the floor."""
        floor = self._floor
        if not 0 <= marker_height < floor.camera_height:
            raise ValueError(
                f"marker height {marker_height} m must be in [0, camera height "
                f"{floor.camera_height} m)"
            )
        quads = self.floor_corners(sightings)
        shrink = (floor.camera_height - marker_height) / floor.camera_height
        nadir = np.array(floor.nadir)
        poses = []
        for sighting, quad in zip(sightings, quads, strict=True):
            centre = nadir + (quad.mean(axis=0) - nadir) * shrink
            poses.append(
                FloorPose(sighting.marker, float(centre[0]), float(centre[1]), square_heading(quad))
            )
        return tuple(poses)
