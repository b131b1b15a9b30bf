"""The floor frame from reference markers: a homography fitted to their corners, checked.

See arena.vision.calibration for the model; each reference is checked by a fit of the others.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from arena.vision.calibration import (
    DEFAULT_CAMERA_HEIGHT,
    HEIGHT_WARN,
    MIN_REFERENCES,
    RESIDUAL_WARN_M,
    RESIDUAL_WARN_THREE_M,
    Calibration,
    CalibrationError,
    FloorFrame,
    LensModel,
    ReferenceFit,
    ReferenceMarker,
)
from arena.vision.detector import DetectorSettings, MarkerDetector
from arena.vision.markers import DEFAULT_DICTIONARY, square_corners, square_heading


def parse_reference(text: str) -> ReferenceMarker:
    """A reference marker from 'ID:X,Y' (metres); ValueError says what is wrong."""
    try:
        marker, place = text.split(":")
        x, y = place.split(",")
        return ReferenceMarker(int(marker), float(x), float(y))
    except ValueError:
        raise ValueError(f"reference {text!r} is not ID:X,Y (e.g. 40:0.15,0.15)") from None


def calibrate_floor(
    image: NDArray[np.uint8],
    references: Sequence[ReferenceMarker],
    marker_size: float,
    lens: LensModel | None = None,
    dictionary: str = DEFAULT_DICTIONARY,
    camera_height: float | None = None,
) -> Calibration:
    """The floor frame from reference markers at known floor positions in one frame."""
    if marker_size <= 0:
        raise CalibrationError(f"marker size must be positive, not {marker_size}")
    if camera_height is not None and camera_height <= 0:
        raise CalibrationError(f"camera height must be positive, not {camera_height}")
    ids = [r.marker for r in references]
    if len(set(ids)) != len(ids):
        raise CalibrationError(f"give each reference marker once (got ids {ids})")
    if len(ids) < MIN_REFERENCES:
        raise CalibrationError(
            f"a floor frame needs at least {MIN_REFERENCES} reference markers, got {len(ids)}: "
            "with fewer, no marker checks the others, so a wrong position goes unseen"
        )
    found = {s.marker: s for s in MarkerDetector(DetectorSettings(dictionary)).detect(image)}
    missing = [m for m in ids if m not in found]
    if missing:
        seen = ", ".join(str(m) for m in sorted(found)) or "none"
        raise CalibrationError(f"reference markers {missing} not found (markers seen: {seen})")
    pixels = np.array([found[m].corners for m in ids])
    if lens is not None:
        pixels = lens.undistort(pixels.reshape(-1, 2)).reshape(-1, 4, 2)
    rough = _rough_map(pixels, references, marker_size)
    headings = []
    for quad in pixels:
        mapped_quad = cv2.perspectiveTransform(quad.reshape(-1, 1, 2), rough)
        heading = square_heading(np.asarray(mapped_quad, np.float64).reshape(4, 2))
        quarter = round(heading / (math.pi / 2)) % 4  # facing +x, +y, -x or -y
        headings.append((0.0, math.pi / 2, math.pi, -math.pi / 2)[quarter])
    floor_pts = np.array(
        [
            square_corners(r.x, r.y, h, marker_size)
            for r, h in zip(references, headings, strict=True)
        ]
    )
    found_h, _ = cv2.findHomography(pixels.reshape(-1, 2), floor_pts.reshape(-1, 2), 0)
    if found_h is None:
        raise CalibrationError("the reference markers do not determine a floor frame")
    homography = np.asarray(found_h, np.float64)
    mapped = cv2.perspectiveTransform(pixels.reshape(-1, 1, 2), homography).reshape(-1, 4, 2)
    errors = np.linalg.norm(mapped - floor_pts, axis=2)
    size = image.shape[1], image.shape[0]
    height, nadir, source = _camera_place(pixels, floor_pts, homography, lens, size, camera_height)
    residuals = [_left_out_residual(pixels, floor_pts, references, i) for i in range(len(ids))]
    implied = _implied_heights(pixels, marker_size, lens)
    floor = FloorFrame(
        homography=tuple(tuple(float(v) for v in row) for row in homography / homography[2, 2]),
        camera_height=height,
        nadir=nadir,
        height_source=source,
        marker_size=marker_size,
        references=tuple(
            ReferenceFit(r.marker, r.x, r.y, h, float(e.mean()), res, above)
            for r, h, e, res, above in zip(
                references, headings, errors, residuals, implied, strict=True
            )
        ),
        rms_m=float(np.sqrt((errors**2).mean())),
        max_m=float(errors.max()),
    )
    return Calibration(size, dictionary, lens, floor)


def _left_out_residual(
    pixels: NDArray[np.float64],
    floor_pts: NDArray[np.float64],
    references: Sequence[ReferenceMarker],
    left_out: int,
) -> float:
    """Distance (m) from a reference's given centre to where the others' fit puts it.

    Three or more others: a homography; two: an affine map (least squares), since two small
    squares leave a homography's perspective terms unsettled (a camera looking straight down
    is close to affine).
    """
    keep = [i for i in range(len(references)) if i != left_out]
    source = pixels[keep].reshape(-1, 2)
    target = floor_pts[keep].reshape(-1, 2)
    corners = pixels[left_out].reshape(-1, 2)
    if len(keep) >= 3:
        fitted, _ = cv2.findHomography(source, target, 0)
        if fitted is None:
            return math.inf
        centre = cv2.perspectiveTransform(
            corners.reshape(-1, 1, 2), np.asarray(fitted, np.float64)
        ).reshape(4, 2)
    else:
        design = np.hstack([source, np.ones((len(source), 1))])
        affine, *_ = np.linalg.lstsq(design, target, rcond=None)
        centre = np.hstack([corners, np.ones((4, 1))]) @ affine
    ref = references[left_out]
    return float(np.hypot(*(centre.mean(axis=0) - (ref.x, ref.y))))


def _implied_heights(
    pixels: NDArray[np.float64], marker_size: float, lens: LensModel | None
) -> list[float | None]:
    """Per marker, the camera height its size in (undistorted) pixels implies; None without
    a lens calibration (no focal length)."""
    if lens is None:
        return [None] * len(pixels)
    focal = float(np.sqrt(lens.camera_matrix()[0, 0] * lens.camera_matrix()[1, 1]))
    heights: list[float | None] = []
    for quad in pixels:
        side = float(np.mean(np.linalg.norm(quad - np.roll(quad, 1, axis=0), axis=1)))
        heights.append(focal * marker_size / side)
    return heights


def floor_warnings(floor: FloorFrame, given_height: float | None) -> list[str]:
    """What in a fitted floor frame is suspect: a reference the others disagree with, or a
    camera height its markers' sizes contradict (a wrong marker size or height)."""
    warnings = []
    limit = RESIDUAL_WARN_M if len(floor.references) > MIN_REFERENCES else RESIDUAL_WARN_THREE_M
    for ref in floor.references:
        if ref.residual_m > limit:
            warnings.append(
                f"marker {ref.marker}: the other references put it {ref.residual_m * 100:.1f} cm "
                f"from ({ref.x:.3f}, {ref.y:.3f}) m: is its position right?"
            )
    implied = [r.implied_height_m for r in floor.references if r.implied_height_m is not None]
    if implied:
        height = float(np.median(implied))
        compare = given_height if given_height is not None else floor.camera_height
        what = "--camera-height" if given_height is not None else "the camera pose"
        if abs(height - compare) > HEIGHT_WARN * compare:
            warnings.append(
                f"the markers' size implies a camera {height:.3f} m up, {what} says "
                f"{compare:.3f} m: is --marker-size {floor.marker_size:g} m right?"
            )
    return warnings


def _rough_map(
    pixels: NDArray[np.float64], references: Sequence[ReferenceMarker], marker_size: float
) -> NDArray[np.float64]:
    """A first pixel -> floor map from marker centres (4+: homography, 3: affine, 2: similar).

    One marker alone is taken to face +y (upright in a frame whose +x points right).
    """
    centres = pixels.mean(axis=1)
    floor = np.array([[r.x, r.y] for r in references])
    n = len(references)
    if n >= 4:
        rough, _ = cv2.findHomography(centres, floor, 0)
        if rough is not None:
            return np.asarray(rough, float)
    if n == 3:
        affine = cv2.getAffineTransform(centres.astype(np.float32), floor.astype(np.float32))
        return np.vstack([affine, [0.0, 0.0, 1.0]])
    if n == 2:
        # Seen from above, the floor is not mirrored: image y runs along floor -y.
        q = centres[:, 0] - 1j * centres[:, 1]
        f = floor[:, 0] + 1j * floor[:, 1]
        if abs(q[1] - q[0]) == 0:
            raise CalibrationError("the two reference markers are seen at the same place")
        a = (f[1] - f[0]) / (q[1] - q[0])
        b = f[0] - a * q[0]
        return np.array([[a.real, a.imag, b.real], [a.imag, -a.real, b.imag], [0.0, 0.0, 1.0]])
    ref = references[0]
    floor_pts = square_corners(ref.x, ref.y, math.pi / 2, marker_size)
    return np.asarray(
        cv2.getPerspectiveTransform(pixels[0].astype(np.float32), floor_pts.astype(np.float32)),
        float,
    )


def _camera_place(
    pixels: NDArray[np.float64],
    floor_pts: NDArray[np.float64],
    homography: NDArray[np.float64],
    lens: LensModel | None,
    size: tuple[int, int],
    camera_height: float | None,
) -> tuple[float, tuple[float, float], str]:
    """Camera height (m), nadir (floor m) and where the height came from."""
    if lens is not None:
        objects = np.hstack([floor_pts.reshape(-1, 2), np.zeros((floor_pts.size // 2, 1))])
        ok, rvec, tvec = cv2.solvePnP(
            objects,
            pixels.reshape(-1, 1, 2),
            lens.camera_matrix(),
            None,
            flags=cv2.SOLVEPNP_ITERATIVE,
        )
        if ok:
            rotation, _ = cv2.Rodrigues(rvec)
            centre = -rotation.T @ tvec.ravel()
            nadir = (float(centre[0]), float(centre[1]))
            if camera_height is not None:
                return camera_height, nadir, "given"
            return abs(float(centre[2])), nadir, "camera pose"
    principal = np.array([[(size[0] - 1) / 2, (size[1] - 1) / 2]])
    if lens is not None:
        principal = lens.camera_matrix()[:2, 2].reshape(1, 2)
    under = cv2.perspectiveTransform(principal.reshape(-1, 1, 2), homography).ravel()
    height = camera_height if camera_height is not None else DEFAULT_CAMERA_HEIGHT
    source = "given" if camera_height is not None else "default"
    return height, (float(under[0]), float(under[1])), source
