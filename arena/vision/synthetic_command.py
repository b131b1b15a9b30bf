"""`python -m arena synthetic`: a camera-less arena to try the whole tracking path with.

Renders, through the project's own synthetic camera (arena.vision.synthetic: the 2.5 m
overhead view, lens distortion, uneven light, noise), what a real arena day starts from:
ChArUco board views for `calibrate camera`, one frame of the four floor reference markers
for `calibrate floor`, and a folder of frames with robots driving, to serve with
`arena serve --camera FOLDER --calibration ... --time-source fixes`. The robots' true poses
go to truth.csv, so what the server reports can be checked against them.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from arena.vision.board import BoardSpec
from arena.vision.synthetic import FrameRenderer, MarkerPose, default_references, render_board_views
from arena.vision.tracker import CORE_HEIGHT, ROBOT_MARKER_SIZE

DEFAULT_FRAMES = 150
DEFAULT_ROBOTS = 2
ROBOT_SPEED_M_S = 0.1  # a brisk robot, so 5 s of frames show a path
FRAME_HZ = 30.0  # what `arena serve --camera FOLDER` stamps frames with (the folder source)


def register(subparsers: Any) -> None:
    """Add `synthetic` to the arena's argument parser."""
    synthetic = subparsers.add_parser(
        "synthetic",
        help="render board views, a floor frame and driving robots (try it without a camera)",
        description=__doc__.split("\n\n")[1].replace("\n", " "),
    )
    synthetic.add_argument("--out", type=Path, required=True, help="folder to write into")
    synthetic.add_argument(
        "--frames", type=int, default=DEFAULT_FRAMES, help=f"robot frames ({DEFAULT_FRAMES})"
    )
    synthetic.add_argument(
        "--robots", type=int, default=DEFAULT_ROBOTS, help=f"robots, markers 1.. ({DEFAULT_ROBOTS})"
    )
    synthetic.add_argument("--board-views", type=int, default=12, help="ChArUco views (12)")
    synthetic.add_argument("--seed", type=int, default=0, help="makes the scene repeatable")
    synthetic.set_defaults(run=run_synthetic)


def robot_path(index: int, frame: int) -> MarkerPose:
    """Robot `index` (marker index + 1) driving a circle of its own across the floor."""
    centre_x, centre_y = 0.8 + 1.4 * (index % 2), 0.7 + 0.8 * (index // 2 % 2)
    radius = 0.4
    angle = ROBOT_SPEED_M_S * frame / FRAME_HZ / radius + index
    x, y = centre_x + radius * math.cos(angle), centre_y + radius * math.sin(angle)
    return MarkerPose(index + 1, x, y, angle + math.pi / 2, CORE_HEIGHT, ROBOT_MARKER_SIZE)


def run_synthetic(args: argparse.Namespace) -> int:
    """Write the scene; print the commands that use it."""
    if args.frames < 1 or not 1 <= args.robots <= 8 or args.board_views < 3:
        print("error: --frames >= 1, --robots 1..8, --board-views >= 3", flush=True)
        return 2
    out: Path = args.out
    rng = np.random.default_rng(args.seed)
    renderer = FrameRenderer(seed=args.seed)
    boards = out / "board-views"
    frames = out / "frames"
    boards.mkdir(parents=True, exist_ok=True)
    frames.mkdir(parents=True, exist_ok=True)
    for i, view in enumerate(render_board_views(renderer, BoardSpec(), rng, args.board_views)):
        cv2.imwrite(str(boards / f"view-{i:02d}.png"), view)
    cv2.imwrite(str(out / "floor.png"), renderer.render([], rng).image)
    with (out / "truth.csv").open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["frame", "t_s", "marker", "x_m", "y_m", "heading_rad"])
        for k in range(args.frames):
            poses = [robot_path(i, k) for i in range(args.robots)]
            cv2.imwrite(str(frames / f"{k:04d}.png"), renderer.render(poses, rng).image)
            for pose in poses:
                writer.writerow(
                    [
                        k,
                        f"{k / FRAME_HZ:.3f}",
                        pose.marker,
                        f"{pose.x:.4f}",
                        f"{pose.y:.4f}",
                        f"{math.remainder(pose.heading, math.tau):.4f}",
                    ]
                )
    references = " ".join(f"--reference {r.marker}:{r.x:g},{r.y:g}" for r in default_references())
    print(
        f"wrote {args.board_views} board views, floor.png, {args.frames} frames and "
        f"truth.csv to {out}; next:"
    )
    print(f"  tol-arena calibrate camera {boards} --out {out / 'lens.json'}")
    print(
        f"  tol-arena calibrate floor {out / 'floor.png'} --intrinsics "
        f"{out / 'lens.json'} --marker-size 0.10 {references} --camera-height 2.5 "
        f"--out {out / 'arena-cal.json'}"
    )
    print(
        f"  tol-arena serve --camera {frames} --calibration {out / 'arena-cal.json'} "
        "--time-source fixes --data arena-data-synthetic"
    )
    return 0
