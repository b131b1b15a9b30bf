"""Tracking client against a real HTTP server on loopback: signatures, retries, invalid answers."""

from __future__ import annotations

import pytest

from firmware.credentials import RobotKey
from firmware.tracking import TrackingClient, WindowMeasurement, measurement_from_json
from tests.firmware.tracking_server import FakeTracker


def test_start_then_fitness_signed_with_the_robot_key() -> None:
    key = RobotKey.generate()
    with FakeTracker(key=key) as tracker:
        client = TrackingClient(tracker.url, 7, key, timeout_s=1.0, retries=0)
        assert client.start_window()
        measurement = client.fetch_measurement()
        assert measurement is not None and measurement.duration_s > 0.0
        assert measurement.path_m == pytest.approx(1.5 * measurement.displacement_m)
        assert tracker.requests[0] == ("POST", "/api/tracking/7/start", "7")
        assert tracker.requests[1] == ("GET", "/api/tracking/7/fitness", "7")


def test_wrong_key_and_unknown_marker_give_no_fitness() -> None:
    right = RobotKey.generate()
    with FakeTracker(key=right) as tracker:
        client = TrackingClient(tracker.url, 7, RobotKey.generate(), timeout_s=1.0, retries=2)
        assert not client.start_window()
        assert "HTTP 401" in (client.last_error or "")
        assert len(tracker.requests) == 1  # 4xx is an answer: no retries
        good = TrackingClient(tracker.url, 8, right, timeout_s=1.0, retries=0)
        assert good.fetch_measurement() is None and "HTTP 404" in (good.last_error or "")


def test_server_errors_are_retried_with_backoff() -> None:
    waits: list[float] = []
    with FakeTracker(fail_fitness=2) as tracker:
        client = TrackingClient(tracker.url, 1, timeout_s=1.0, retries=2, sleep=waits.append)
        client.start_window()
        assert client.fetch_measurement() is not None
        assert waits == [0.2, 0.4]


def test_unreachable_server_gives_none_after_bounded_retries() -> None:
    waits: list[float] = []
    client = TrackingClient("http://127.0.0.1:9", 1, timeout_s=0.2, retries=3, sleep=waits.append)
    assert client.fetch_measurement() is None
    assert len(waits) == 3 and "refused" in (client.last_error or "").lower()


def test_measurement_json_validation() -> None:
    good = {"displacement": 0.5, "path": 0.7, "duration": 30.0}
    assert measurement_from_json(good) == WindowMeasurement(0.5, 0.7, 30.0)
    assert measurement_from_json({**good, "path": 0.4}) == WindowMeasurement(0.5, 0.5, 30.0)
    assert measurement_from_json({**good, "valid": False}) is None
    assert measurement_from_json({**good, "duration": float("nan")}) is None
    old = {"displacement_m": 0.5, "path_length_m": 0.7, "duration_s": 30.0}
    assert measurement_from_json(old) is None  # one spelling: the arena's
    assert measurement_from_json({"displacement": 0.5}) is None
    assert measurement_from_json([1, 2]) is None
