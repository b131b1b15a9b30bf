"""Lens intrinsics from ChArUco views, floor frames from reference markers, calibration files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from arena.vision.board import BoardSpec
from arena.vision.calibration import (
    CalibrationError,
    ReferenceMarker,
    calibrate_camera,
    load_calibration,
)
from arena.vision.floor_calibration import calibrate_floor, floor_warnings, parse_reference
from arena.vision.synthetic import (
    FrameRenderer,
    MarkerPose,
    SyntheticCamera,
    default_references,
    render_board_views,
)
from tests.arena.vision_helpers import floor_calibration, true_lens

CAMERA = SyntheticCamera(width=1280, height=720, focal_px=900.0, k1=-0.12, k2=0.02)


@pytest.fixture(scope="module")
def board_views() -> list[np.ndarray]:
    renderer = FrameRenderer(camera=CAMERA, references=())
    return render_board_views(renderer, BoardSpec(), np.random.default_rng(5), 8)


def test_charuco_recovers_known_intrinsics(board_views: list[np.ndarray]) -> None:
    lens = calibrate_camera(board_views, BoardSpec())
    k = lens.camera_matrix()
    assert (k[0, 0], k[1, 1]) == pytest.approx((900.0, 900.0), rel=0.01)
    assert (k[0, 2], k[1, 2]) == pytest.approx((639.5, 359.5), abs=5.0)
    assert lens.distortion[0] == pytest.approx(-0.12, abs=0.02)
    assert lens.rms_px < 0.5
    # Undistorting a distorted pixel lands where the distortion-free camera would see it.
    world = np.array([[1.9, 1.5, 0.0]])
    seen = CAMERA.project(world)
    ideal = CAMERA.project(world, distorted=False)
    assert lens.undistort(seen) == pytest.approx(ideal, abs=1.0)


def test_fisheye_model_fits_too(board_views: list[np.ndarray]) -> None:
    lens = calibrate_camera(board_views, BoardSpec(), "fisheye")
    assert lens.model == "fisheye" and len(lens.distortion) == 4
    assert lens.camera_matrix()[0, 0] == pytest.approx(900.0, rel=0.02)
    seen = CAMERA.project(np.array([[1.9, 1.5, 0.0]]))
    ideal = CAMERA.project(np.array([[1.9, 1.5, 0.0]]), distorted=False)
    assert lens.undistort(seen) == pytest.approx(ideal, abs=2.0)


def test_too_few_board_views_is_an_error(board_views: list[np.ndarray]) -> None:
    with pytest.raises(CalibrationError, match="at least 3"):
        calibrate_camera(board_views[:2], BoardSpec())


@pytest.mark.parametrize("count", [3, 4])
def test_floor_frame_from_three_or_more_rotated_references(count: int) -> None:
    spots = [
        (0.3, 0.3, math.pi / 2),
        (2.7, 0.4, 0.0),
        (2.6, 1.9, math.pi),
        (0.4, 1.8, -math.pi / 2),
    ]
    refs = tuple(MarkerPose(40 + i, x, y, h, 0.0, 0.12) for i, (x, y, h) in enumerate(spots))
    refs = refs[:count]
    renderer = FrameRenderer(camera=SyntheticCamera(k1=0.0, k2=0.0), references=refs, seed=3)
    frame = renderer.render([], np.random.default_rng(1))
    calibration = calibrate_floor(
        frame.image, [ReferenceMarker(r.marker, r.x, r.y) for r in refs], 0.12
    )
    floor = calibration.require_floor()
    assert [r.heading for r in floor.references] == pytest.approx([r.heading for r in refs])
    assert floor.rms_m < 0.003
    far = np.array([[2.0, 1.2, 0.0]])
    mapped = floor.to_floor(renderer.camera.project(far))
    assert mapped[0] == pytest.approx([2.0, 1.2], abs=0.004)
    assert max(r.residual_m for r in floor.references) < (0.01 if count == 4 else 0.04)
    assert floor_warnings(floor, None) == []


def test_calibration_file_round_trip(tmp_path: Path) -> None:
    renderer = FrameRenderer(seed=2)
    calibration = floor_calibration(renderer, true_lens(renderer))
    path = tmp_path / "cal.json"
    calibration.save(path)
    assert load_calibration(path) == calibration


def test_given_camera_height_and_default(tmp_path: Path) -> None:
    renderer = FrameRenderer(camera=SyntheticCamera(k1=0.0, k2=0.0), seed=2)
    default = floor_calibration(renderer, None).require_floor()
    assert (default.camera_height, default.height_source) == (2.5, "default")
    assert default.nadir == pytest.approx((1.5, 1.1), abs=0.003)
    given = floor_calibration(renderer, None, camera_height=2.2).require_floor()
    assert (given.camera_height, given.height_source) == (2.2, "given")


def test_bad_calibration_files_name_the_problem(tmp_path: Path) -> None:
    renderer = FrameRenderer(camera=SyntheticCamera(k1=0.0, k2=0.0), seed=2)
    good = floor_calibration(renderer, None).to_json()
    path = tmp_path / "c.json"
    cases = [
        ({**good, "version": 9}, "version 9"),
        ({**good, "format": "other"}, "not an arena-calibration"),
        ({k: v for k, v in good.items() if k != "image_size"}, "missing field 'image_size'"),
        ({**good, "dictionary": "DICT_NOPE"}, "unknown ArUco dictionary"),
        ({**good, "floor": {**good["floor"], "homography": [[1, 0], [0, 1]]}}, "3x3"),
    ]
    for data, message in cases:
        path.write_text(json.dumps(data))
        with pytest.raises(CalibrationError, match=message):
            load_calibration(path)
    with pytest.raises(CalibrationError, match="cannot read"):
        load_calibration(tmp_path / "absent.json")


def test_reference_parsing() -> None:
    assert parse_reference("40:0.15,2.05") == ReferenceMarker(40, 0.15, 2.05)
    for bad in ("40", "40:1", "x:1,2", "40:1,2,3"):
        with pytest.raises(ValueError, match="ID:X,Y"):
            parse_reference(bad)


def test_duplicate_or_missing_references_are_errors() -> None:
    renderer = FrameRenderer(camera=SyntheticCamera(k1=0.0, k2=0.0), seed=2)
    image = renderer.render([], np.random.default_rng(0)).image
    with pytest.raises(CalibrationError, match="once"):
        calibrate_floor(image, [ReferenceMarker(40, 0, 0), ReferenceMarker(40, 1, 1)], 0.1)
    refs = [ReferenceMarker(r.marker, r.x, r.y) for r in default_references()]
    with pytest.raises(CalibrationError, match=r"\[9\] not found"):
        calibrate_floor(image, [ReferenceMarker(9, 0, 0), *refs[:2]], 0.1)
    for few in (refs[:1], refs[:2]):
        with pytest.raises(CalibrationError, match=f"at least 3 reference markers, got {len(few)}"):
            calibrate_floor(image, few, 0.1)
    assert len(default_references()) == 4


def test_a_reference_at_a_wrong_position_is_caught_by_the_others() -> None:
    renderer = FrameRenderer(camera=SyntheticCamera(k1=0.0, k2=0.0), seed=2)
    image = renderer.render([], np.random.default_rng(0)).image
    refs = [ReferenceMarker(r.marker, r.x, r.y) for r in default_references()]
    wrong = [
        refs[0],
        refs[1],
        ReferenceMarker(refs[2].marker, refs[2].x + 0.10, refs[2].y),
        refs[3],
    ]
    floor = calibrate_floor(image, wrong, 0.1).require_floor()
    residuals = {r.marker: r.residual_m for r in floor.references}
    assert residuals[refs[2].marker] > 0.05  # the 10 cm error shows where it is
    warnings = floor_warnings(floor, None)
    assert any(f"marker {refs[2].marker}:" in w and "position" in w for w in warnings)
    assert floor_warnings(calibrate_floor(image, refs, 0.1).require_floor(), None) == []


def test_the_implied_camera_height_and_a_wrong_marker_size() -> None:
    renderer = FrameRenderer(seed=2)
    lens = true_lens(renderer)
    image = renderer.render([], np.random.default_rng(0)).image
    refs = [ReferenceMarker(r.marker, r.x, r.y) for r in default_references()]
    floor = calibrate_floor(image, refs, 0.1, lens, camera_height=2.5).require_floor()
    for ref in floor.references:
        assert ref.implied_height_m == pytest.approx(2.5, rel=0.03)
    assert floor_warnings(floor, 2.5) == []
    wrong = calibrate_floor(image, refs, 0.08, lens, camera_height=2.5).require_floor()
    assert any("--marker-size 0.08 m" in w for w in floor_warnings(wrong, 2.5))
