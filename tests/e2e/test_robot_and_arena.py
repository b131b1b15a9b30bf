"""The robot's tracking client against the real arena server: the contract between the two."""

from __future__ import annotations

import json
import math
import urllib.request
from pathlib import Path

import pytest

from arena.runner import ArenaServer
from arena.vision.pose_filter import Fix
from firmware.config import FitnessConfig, config_for_body
from firmware.credentials import RobotKey
from firmware.runtime.core import RobotCore
from firmware.runtime.learners import make_learner
from firmware.tracking import TrackingClient, WindowMeasurement
from genome.formats import read_zoo
from tests.arena.server_fixtures import ROBOT3_KEY, keyed_config
from tests.waiting import SAFETY_TIMEOUT_S


def robots_of(port: int) -> dict[int, dict[str, object]]:
    with urllib.request.urlopen(
        f"http://127.0.0.1:{port}/api/robots", timeout=SAFETY_TIMEOUT_S
    ) as response:
        return {r["marker"]: r for r in json.load(response)["robots"]}


def test_a_robot_reports_its_life_state_and_reads_its_fitness(tmp_path: Path) -> None:
    server = ArenaServer(keyed_config(tmp_path / "data"))
    server.serve_in_thread()
    try:
        tracker = server.service.tracker
        client = TrackingClient(f"http://127.0.0.1:{server.port}", 3, ROBOT3_KEY)
        tracker.ingest([Fix(3, 1.0, 1.0, 0.0, 10.0)])
        assert client.start_window()
        assert client.report_state("fertile")
        assert robots_of(server.port)[3]["state"] == "fertile"
        # The robot walks 0.3 m along +x in 10 s.
        tracker.ingest([Fix(3, 1.0 + 0.01 * k, 1.0, 0.0, 10.0 + k / 3) for k in range(31)])
        measurement = client.fetch_measurement()
        assert measurement is not None
        assert abs(measurement.displacement_m - 0.3) < 0.02
        assert abs(measurement.duration_s - 10.0) < 0.1
        # A wrong state or a wrong key is refused, not crashed on.
        assert not client.report_state("sleeping")
        impostor = TrackingClient(f"http://127.0.0.1:{server.port}", 3, RobotKey.generate())
        assert not impostor.report_state("mating")
        assert "HTTP 403" in (impostor.last_error or "")
        # The arena's certificate of the robot's key checks out against its public key.
        authority = server.service.authority.key.public
        certificate = client.fetch_certificate(authority)
        assert certificate is not None and certificate.public_key == ROBOT3_KEY.public_hex
        assert impostor.fetch_certificate(authority) is None
        assert "not this robot's" in (impostor.last_error or "")
    finally:
        server.close()


def test_a_robot_steering_by_light_reads_its_progress_towards_the_leds(tmp_path: Path) -> None:
    """towards_light: the client asks for eq. 6.2 along the LEDs' bearing; the core scores it."""
    server = ArenaServer(keyed_config(tmp_path / "data"))
    server.serve_in_thread()
    try:
        tracker = server.service.tracker
        url = f"http://127.0.0.1:{server.port}"
        client = TrackingClient(url, 3, ROBOT3_KEY, towards_light=True)
        plain = TrackingClient(url, 3, ROBOT3_KEY)
        area = server.service.config.arena.mating_area
        tracker.ingest([Fix(3, 1.0, 1.0, 0.0, 10.0)])
        assert client.start_window()
        # 0.3 m along +x: the part of it along the bearing of the LEDs counts.
        tracker.ingest([Fix(3, 1.0 + 0.01 * k, 1.0, 0.0, 10.0 + k / 3) for k in range(31)])
        measurement = client.fetch_measurement()
        bearing = math.atan2(area.y - 1.0, area.x - 1.0)
        assert measurement is not None and measurement.towards_light_m is not None
        assert measurement.towards_light_m == pytest.approx(0.3 * math.cos(bearing), abs=0.02)
        untold = plain.fetch_measurement()
        assert untold is not None and untold.towards_light_m is None
        steering = FitnessConfig(path=0.0, displacement=0.0, light=0.0, towards_light=1.0)
        config = config_for_body(read_zoo("spider9").body, "s", 3).replace(
            fitness=steering, evaluation_time_s=10.0
        )
        core = RobotCore(config, make_learner(config))
        assert core.fitness_of(measurement, None)[0] == pytest.approx(measurement.towards_light_m)
        assert core.fitness_of(untold, None) == (
            None,
            "the tracking server gave no progress towards the light",
        )
        away = WindowMeasurement(0.3, 0.3, 10.0, -0.3)
        assert core.fitness_of(away, None) == (0.0, "ok")  # walking away scores as standing
    finally:
        server.close()


def test_a_navigating_robot_reads_its_poses_the_mating_area_and_the_others(tmp_path: Path) -> None:
    """The fitness answer carries the window's start and end poses; /api/arena and
    /api/robots give the navigator its target, the floor and where the other robots stand."""
    server = ArenaServer(keyed_config(tmp_path / "data"))
    server.serve_in_thread()
    try:
        tracker = server.service.tracker
        client = TrackingClient(f"http://127.0.0.1:{server.port}", 3, ROBOT3_KEY)
        tracker.ingest([Fix(3, 1.0, 1.0, 0.5, 10.0), Fix(4, 2.0, 1.5, 0.0, 10.0)])
        assert client.start_window()
        # 0.3 m along +x in 10 s while turning from 0.5 to 0.8 rad.
        tracker.ingest(
            [Fix(3, 1.0 + 0.01 * k, 1.0, 0.5 + 0.01 * k, 10.0 + k / 3) for k in range(31)]
        )
        measurement = client.fetch_measurement()
        assert measurement is not None
        start, end = measurement.start_pose, measurement.end_pose
        assert start is not None and end is not None
        assert (start.x, start.y, start.heading) == pytest.approx((1.0, 1.0, 0.5), abs=0.02)
        assert (end.x, end.y, end.heading) == pytest.approx((1.3, 1.0, 0.8), abs=0.02)
        view = client.fetch_arena()
        area = server.service.config.arena.mating_area
        assert view is not None and view.target == pytest.approx((area.x, area.y))
        assert view.floor is not None and view.others == ((2.0, 1.5),)  # not itself
    finally:
        server.close()
