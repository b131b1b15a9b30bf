"""The whole tracking path as the arena runs it: camera frames -> ArUco pipeline -> tracker ->
HTTP API, in a real `python -m arena serve` process fed by a folder of synthetic frames."""

from __future__ import annotations

import math
import signal
import time
from pathlib import Path

import cv2
import numpy as np

from arena.vision.synthetic import FrameRenderer, MarkerPose
from tests.arena.server.test_serve import Served
from tests.arena.vision_helpers import floor_calibration
from tests.waiting import SAFETY_TIMEOUT_S


def test_a_robot_seen_by_the_camera_is_served_at_its_floor_position(tmp_path: Path) -> None:
    renderer = FrameRenderer()
    calibration = floor_calibration(renderer, lens=None)
    cal = tmp_path / "floor.json"
    calibration.save(cal)
    frames = tmp_path / "frames"
    frames.mkdir()
    # Marker 7 drives 0.475 m along +x at heading 30 degrees, then stands still; markers sit
    # 55 mm up on the core.
    rng = np.random.default_rng(3)
    for k in range(40):
        pose = MarkerPose(7, 1.0 + 0.025 * min(k, 19), 1.1, math.radians(30.0), height=0.055)
        cv2.imwrite(str(frames / f"{k:03d}.png"), renderer.render([pose], rng).image)
    config = tmp_path / "arena.toml"
    config.write_text('[tracking]\ntime_source = "fixes"\n')
    served = Served(
        0,
        tmp_path / "data",
        "--config",
        str(config),
        "--camera",
        str(frames),
        "--calibration",
        str(cal),
        "--legacy-port",
        "0",
    )
    try:
        deadline = time.monotonic() + SAFETY_TIMEOUT_S
        position = None
        while time.monotonic() < deadline:
            robots = served.call("GET", "/api/robots")["robots"]
            if robots and robots[0].get("position") is not None:
                position = served.call("GET", "/api/tracking/7/position")
                if abs(position["x"] - 1.475) < 0.01:
                    break
            time.sleep(0.2)
        assert position is not None, "the camera's robot never reached the API"
        assert abs(position["x"] - 1.475) < 0.01 and abs(position["y"] - 1.1) < 0.01
        assert abs(math.remainder(position["heading"] - math.radians(30.0), math.tau)) < 0.02
        # The trail saw the drive: about 0.475 m of displacement.
        fitness = served.call("GET", "/api/tracking/7/fitness")
        assert abs(fitness["displacement"] - 0.475) < 0.03
    finally:
        served.stop(signal.SIGTERM)
