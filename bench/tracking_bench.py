"""Tracking figures: frames/s (one core) and accuracy on synthetic 1920x1080 arena frames.

The camera is 2.5 m above the 3.0 x 2.2 m arena with barrel distortion, blur, sensor
noise and uneven light; 10 robot markers (70 mm, 55 mm up on the core) per frame. The
lens is calibrated from rendered ChArUco views and the floor from four reference
markers, as on the real arena; then tracking is timed and compared with the truth.
"""

from __future__ import annotations

import argparse
import math
import time

import cv2
import numpy as np

from arena.vision.board import BoardSpec
from arena.vision.calibration import ReferenceMarker, calibrate_camera
from arena.vision.floor_calibration import calibrate_floor
from arena.vision.sources import Frame
from arena.vision.synthetic import FrameRenderer, random_robot_poses, render_board_views
from arena.vision.tracker import Tracker, TrackerSettings

HEIGHT = 0.055


def main() -> None:
    """Print the tracking figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=60, help="frames to time and score")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    cv2.setNumThreads(1)
    rng = np.random.default_rng(args.seed)
    renderer = FrameRenderer(seed=args.seed)
    lens = calibrate_camera(render_board_views(renderer, BoardSpec(), rng, 12, 0.8), BoardSpec())
    refs = [ReferenceMarker(p.marker, p.x, p.y) for p in renderer.references]
    calibration = calibrate_floor(renderer.render([], rng).image, refs, 0.10, lens)
    floor = calibration.require_floor()
    k = lens.camera_matrix()
    print(
        f"lens from {lens.views} ChArUco views: f {k[0, 0]:.1f} px (true "
        f"{renderer.camera.focal_px:.1f}), k1 {lens.distortion[0]:.4f} (true "
        f"{renderer.camera.k1}), RMS {lens.rms_px:.3f} px"
    )
    print(
        f"floor: reprojection RMS {floor.rms_m * 1000:.2f} mm; camera "
        f"{floor.camera_height:.3f} m up over ({floor.nadir[0]:.3f}, {floor.nadir[1]:.3f})"
    )
    tracker = Tracker(calibration, TrackerSettings(marker_height=HEIGHT))
    frames = []
    for index in range(args.frames):
        poses = random_robot_poses(rng, 10, height=HEIGHT, keep_out=renderer.references)
        frames.append((Frame(index, index / 30, renderer.render(poses, rng).image), poses))
    for frame, _ in frames[:3]:
        tracker.process(frame)  # warm-up
    positions: list[float] = []
    headings: list[float] = []
    wrong = missed = 0
    elapsed = 0.0
    for frame, poses in frames:
        start = time.perf_counter()
        result = tracker.process(frame)
        elapsed += time.perf_counter() - start
        truth = {p.marker: p for p in poses}
        for pose in result.poses:
            real = truth.get(pose.marker)
            if real is None:
                wrong += 1
                continue
            positions.append(math.hypot(pose.x - real.x, pose.y - real.y))
            headings.append(math.remainder(pose.heading - real.heading, 2 * math.pi))
        missed += len(poses) - len(result.poses)
    fps = len(frames) / elapsed
    pos_rms = math.sqrt(np.mean(np.square(positions))) * 1000
    head_rms = math.degrees(math.sqrt(np.mean(np.square(headings))))
    print(
        f"detection scale {tracker.detector.settings.detection_scale():.2f}, "
        f"{len(frames)} frames of 1920x1080 with 10 robots, one core"
    )
    print(f"frames/s (detection + pose): {fps:.1f}  (target >= 60)")
    print(
        f"position error RMS: {pos_rms:.2f} mm, max {max(positions) * 1000:.2f} mm  (target <= 3)"
    )
    print(
        f"heading error RMS: {head_rms:.3f} deg, max {math.degrees(max(map(abs, headings))):.3f} "
        f"deg  (target <= 1)"
    )
    print(f"wrong ids: {wrong}, missed markers: {missed} of {10 * len(frames)}")


if __name__ == "__main__":
    main()
