"""`python -m arena calibrate camera|floor|board` and `python -m arena track`."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import cv2

from arena.vision.board import BoardSpec, write_board
from arena.vision.calibration import (
    DEFAULT_CAMERA_HEIGHT,
    Calibration,
    CalibrationError,
    calibrate_camera,
    load_calibration,
)
from arena.vision.floor_calibration import calibrate_floor, floor_warnings, parse_reference
from arena.vision.markers import DEFAULT_DICTIONARY
from arena.vision.sources import IMAGE_SUFFIXES, CaptureSettings, SourceError, open_source
from arena.vision.tracker import (
    CORE_HEIGHT,
    ROBOT_MARKER_SIZE,
    Tracker,
    TrackerSettings,
    TrackingError,
)

_ERRORS = (CalibrationError, SourceError, TrackingError, ValueError, OSError)


def register(subparsers: Any) -> None:
    """Add `calibrate` (camera, floor, board) and `track` to the arena's argument parser."""
    calibrate = subparsers.add_parser("calibrate", help="calibrate the overhead camera")
    steps = calibrate.add_subparsers(dest="step", required=True)

    camera = steps.add_parser(
        "camera",
        help="lens intrinsics from ChArUco board images",
        description="Lens intrinsics from 10-20 views of the printed ChArUco board "
        "(see `calibrate board`), tilted and spread over the whole image.",
    )
    camera.add_argument("images", nargs="+", type=Path, help="board images, or a folder of them")
    _board_arguments(camera)
    camera.add_argument("--fisheye", action="store_true", help="fisheye lens model (wide lenses)")
    camera.add_argument("--out", type=Path, required=True, help="calibration file to write")
    camera.set_defaults(run=run_calibrate_camera)

    floor = steps.add_parser(
        "floor",
        help="the floor frame from reference markers at known floor positions",
        description="Fit the image-to-floor mapping to reference markers lying flat and "
        "axis-aligned at known floor positions (their centres, in metres).",
    )
    floor.add_argument("image", type=Path, help="a frame showing the reference markers")
    floor.add_argument(
        "--reference",
        nargs="+",
        action="extend",
        required=True,
        metavar="ID:X,Y",
        help="reference marker id and its centre's floor position (m); at least 3, as one "
        "flag with several values or the flag repeated",
    )
    floor.add_argument(
        "--marker-size",
        type=float,
        required=True,
        metavar="M",
        help="side of the reference markers' black square (m)",
    )
    floor.add_argument("--intrinsics", type=Path, help="file from `calibrate camera` (lens)")
    floor.add_argument(
        "--camera-height",
        type=float,
        metavar="H",
        help="camera height above the floor (m); from the lens calibration "
        f"when known, else {DEFAULT_CAMERA_HEIGHT}",
    )
    floor.add_argument(
        "--dictionary", default=None, help=f"ArUco dictionary ({DEFAULT_DICTIONARY})"
    )
    floor.add_argument("--out", type=Path, required=True, help="calibration file to write")
    floor.set_defaults(run=run_calibrate_floor)

    board = steps.add_parser("board", help="write the printable ChArUco board (PNG and PDF)")
    _board_arguments(board)
    board.add_argument("--dpi", type=int, default=300, help="PNG resolution (300)")
    board.add_argument(
        "--out", type=Path, required=True, help="file stem: writes STEM.png and STEM.pdf"
    )
    board.set_defaults(run=run_calibrate_board)

    track = subparsers.add_parser(
        "track",
        help="track robot markers in a camera, stream, video or image folder",
        description="Print each robot marker's floor pose per frame (reference markers "
        "are left out).",
    )
    track.add_argument("source", help="camera index or /dev/videoN, rtsp:// URL, video, folder")
    track.add_argument("--calibration", type=Path, required=True, help="calibration file")
    track.add_argument(
        "--marker-height",
        type=float,
        default=CORE_HEIGHT,
        metavar="H",
        help=f"robot markers' height above the floor (m, {CORE_HEIGHT})",
    )
    track.add_argument(
        "--marker-size",
        type=float,
        default=ROBOT_MARKER_SIZE,
        metavar="M",
        help=f"robot markers' size (m, {ROBOT_MARKER_SIZE}): tunes the detector",
    )
    track.add_argument("--scale", type=float, help="detection downscale (1 = full frame)")
    track.add_argument(
        "--filter", action="store_true", help="smooth and gate the poses (adds the fix age)"
    )
    track.add_argument("--json", action="store_true", help="one JSON line per marker per frame")
    track.add_argument("--frames", type=int, help="stop after this many frames")
    track.add_argument("--width", type=int, help="camera frame width")
    track.add_argument("--height", type=int, help="camera frame height")
    track.add_argument("--fps", type=float, help="camera frame rate (folders: time step)")
    track.set_defaults(run=run_track)


def _board_arguments(parser: argparse.ArgumentParser) -> None:
    """The ChArUco board's layout options (defaults: the A4 board)."""
    default = BoardSpec()
    parser.add_argument(
        "--squares",
        default=f"{default.squares_x}x{default.squares_y}",
        help="squares across x down",
    )
    parser.add_argument(
        "--square-size", type=float, default=default.square_size, help="square side as printed (m)"
    )
    parser.add_argument(
        "--board-marker-size",
        type=float,
        default=default.marker_size,
        help="marker side as printed (m)",
    )
    parser.add_argument("--board-dictionary", default=default.dictionary, help="ArUco dictionary")


def _board(args: argparse.Namespace) -> BoardSpec:
    """The board from the command line."""
    try:
        across, down = (int(v) for v in args.squares.lower().split("x"))
    except ValueError:
        raise ValueError(f"--squares {args.squares!r} is not like 7x5") from None
    return BoardSpec(across, down, args.square_size, args.board_marker_size, args.board_dictionary)


def _fail(command: str, error: Exception) -> int:
    """Report an error without a traceback; exit status 2."""
    print(f"arena {command}: {error}", file=sys.stderr)
    return 2


def _read_image(path: Path) -> Any:
    """An image file, or OSError naming it."""
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise OSError(f"{path}: not a readable image")
    return image


def run_calibrate_camera(args: argparse.Namespace) -> int:
    """Fit lens intrinsics and write them to a calibration file."""
    try:
        paths: list[Path] = []
        for item in args.images:
            if item.is_dir():
                paths += sorted(p for p in item.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
            else:
                paths.append(item)
        images = [_read_image(p) for p in paths]
        board = _board(args)
        lens = calibrate_camera(
            images, board, "fisheye" if args.fisheye else "pinhole", [str(p) for p in paths]
        )
        size = images[0].shape[1], images[0].shape[0]
        Calibration(size, board.dictionary, lens, None).save(args.out)
    except _ERRORS as error:
        return _fail("calibrate camera", error)
    k = lens.camera_matrix()
    print(
        f"{lens.model} lens from {lens.views} of {len(images)} views: "
        f"f = {k[0, 0]:.1f}, {k[1, 1]:.1f} px, centre {k[0, 2]:.1f}, {k[1, 2]:.1f} px, "
        f"reprojection RMS {lens.rms_px:.3f} px -> {args.out}"
    )
    return 0


def run_calibrate_floor(args: argparse.Namespace) -> int:
    """Fit the floor frame and write the calibration file."""
    try:
        references = [parse_reference(r) for r in args.reference]
        lens, dictionary = None, args.dictionary or DEFAULT_DICTIONARY
        image = _read_image(args.image)
        if args.intrinsics is not None:
            intrinsics = load_calibration(args.intrinsics)
            lens = intrinsics.lens
            if lens is None:
                raise CalibrationError(f"{args.intrinsics}: has no lens calibration")
            dictionary = args.dictionary or intrinsics.dictionary
            width, height = intrinsics.image_size
            if (width, height) != (image.shape[1], image.shape[0]):
                raise CalibrationError(
                    f"{args.image}: size differs from the lens calibration's {width}x{height}"
                )
        calibration = calibrate_floor(
            image, references, args.marker_size, lens, dictionary, args.camera_height
        )
        calibration.save(args.out)
    except _ERRORS as error:
        return _fail("calibrate floor", error)
    floor = calibration.require_floor()
    print(
        f"floor frame from {len(floor.references)} reference markers: reprojection RMS "
        f"{floor.rms_m * 1000:.2f} mm, max {floor.max_m * 1000:.2f} mm"
    )
    for ref in floor.references:
        implied = (
            "camera height needs --intrinsics"
            if ref.implied_height_m is None
            else f"implies camera {ref.implied_height_m:.3f} m up"
        )
        print(
            f"  marker {ref.marker} at ({ref.x:.3f}, {ref.y:.3f}) m facing "
            f"{math.degrees(ref.heading):.0f} deg: corner error {ref.error_m * 1000:.2f} mm, "
            f"residual {ref.residual_m * 1000:.1f} mm (the others' fit), {implied}"
        )
    print(
        f"camera {floor.camera_height:.3f} m up ({floor.height_source}) over "
        f"({floor.nadir[0]:.3f}, {floor.nadir[1]:.3f}) m -> {args.out}"
    )
    for warning in floor_warnings(floor, args.camera_height):
        print(f"warning: {warning}", file=sys.stderr)
    return 0


def run_calibrate_board(args: argparse.Namespace) -> int:
    """Write the printable board."""
    try:
        board = _board(args)
        png, pdf = write_board(board, args.out, args.dpi)
    except _ERRORS as error:
        return _fail("calibrate board", error)
    print(f"{board.describe()} -> {png}, {pdf} (print the PDF at 100 %)")
    return 0


def run_track(args: argparse.Namespace) -> int:
    """Track robot markers and print their poses."""
    try:
        settings = TrackerSettings(args.marker_height, args.marker_size, args.scale)
        tracker = Tracker(load_calibration(args.calibration), settings)
        capture = CaptureSettings(args.width, args.height, args.fps)
        with open_source(args.source, capture, args.fps or 30.0) as source:
            for frame in source:
                result = tracker.process(frame)
                for line in _lines(result, tracker, args.filter, args.json):
                    print(line, flush=True)
                if args.frames is not None and frame.index + 1 >= args.frames:
                    break
    except KeyboardInterrupt:
        return 0
    except BrokenPipeError:
        # The reader stopped listening (e.g. `| head`): not an error.
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - Python flushes stdout at exit
        return 0
    except _ERRORS as error:
        return _fail("track", error)
    return 0


def _lines(result: Any, tracker: Tracker, filtered: bool, as_json: bool) -> list[str]:
    """The output lines of one frame: raw poses, or filtered fixes with their age."""
    rows: list[dict[str, Any]] = []
    if filtered:
        for pose in sorted(result.poses, key=lambda p: p.marker):
            fix = tracker.filter.fix(pose.marker)
            age = tracker.filter.age(pose.marker, result.t)
            if fix is not None and age is not None:
                rows.append(
                    {
                        "frame": result.frame,
                        "marker": fix.marker,
                        "x": fix.x,
                        "y": fix.y,
                        "heading": fix.heading,
                        "t": result.t,
                        "age": age,
                    }
                )
    else:
        rows = [
            {
                "frame": result.frame,
                "marker": p.marker,
                "x": p.x,
                "y": p.y,
                "heading": p.heading,
                "t": result.t,
            }
            for p in sorted(result.poses, key=lambda p: p.marker)
        ]
    if as_json:
        return [
            json.dumps({k: round(v, 6) if isinstance(v, float) else v for k, v in r.items()})
            for r in rows
        ]
    return [
        f"frame {r['frame']} marker {r['marker']}: x {r['x']:.4f} m, y {r['y']:.4f} m, "
        f"heading {math.degrees(r['heading']):.1f} deg"
        + (f", age {r['age']:.2f} s" if "age" in r else "")
        for r in rows
    ]
