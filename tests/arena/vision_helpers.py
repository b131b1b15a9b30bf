"""Shared synthetic scenes for the vision tests."""

from __future__ import annotations

import math

import numpy as np

from arena.vision.calibration import Calibration, LensModel, ReferenceMarker
from arena.vision.floor_calibration import calibrate_floor
from arena.vision.synthetic import FrameRenderer, MarkerPose

REFERENCE_SIZE = 0.10


def true_lens(renderer: FrameRenderer) -> LensModel:
    """The synthetic camera's own intrinsics, as if calibrated perfectly."""
    cam = renderer.camera
    matrix = tuple(tuple(float(v) for v in row) for row in cam.matrix())
    return LensModel("pinhole", matrix, tuple(float(v) for v in cam.distortion()), 0.0, 0)


def references_of(renderer: FrameRenderer) -> list[ReferenceMarker]:
    """The renderer's reference markers as calibration input."""
    return [ReferenceMarker(p.marker, p.x, p.y) for p in renderer.references]


def floor_calibration(
    renderer: FrameRenderer,
    lens: LensModel | None,
    seed: int = 0,
    camera_height: float | None = None,
) -> Calibration:
    """A floor calibration from an empty frame of the scene."""
    frame = renderer.render([], np.random.default_rng(seed))
    return calibrate_floor(
        frame.image, references_of(renderer), REFERENCE_SIZE, lens, camera_height=camera_height
    )


def angle_error(measured: float, truth: float) -> float:
    """Signed smallest difference between two angles (rad)."""
    return math.remainder(measured - truth, 2 * math.pi)


def by_marker(poses: tuple[MarkerPose, ...]) -> dict[int, MarkerPose]:
    """Poses keyed by marker id."""
    return {p.marker: p for p in poses}
