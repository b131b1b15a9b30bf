"""/api/tracking: evaluation windows, positions, fitness, trails, and pushed fixes."""

from __future__ import annotations

import math
from typing import Any

from flask import Blueprint, Response, jsonify, request

from arena.server.api.context import require_robot, require_tracker, service
from arena.server.api.errors import ApiError
from arena.server.api.payloads import (
    decimate,
    directed_json,
    fitness_json,
    position_json,
    window_json,
)
from arena.server.api.validation import (
    MAX_COORDINATE_M,
    MAX_HEADING_RAD,
    MAX_MARKER,
    MAX_TIME_S,
    integer,
    json_object,
    number,
    parse_marker,
    query_number,
)
from arena.server.tracker import NoFixError, UnknownRobotError
from arena.vision.pose_filter import Fix
from firmware.tracking import DIRECTED_FIELD, POSES_FIELD

MAX_FIXES_PER_BATCH = 10_000
MAX_TRAIL_POINTS = 2000
# target_deg is measured from the floor's +x, from the robot's heading at the window's start,
# or from the bearing of the mating area's centre (the red LEDs) seen from the window's start.
TARGET_REFERENCES = ("floor", "heading", "light")

tracking = Blueprint("tracking", __name__, url_prefix="/api/tracking")


def _known(marker: int) -> None:
    if not service().tracker.known(marker):
        raise ApiError(404, str(UnknownRobotError(marker)))


@tracking.post("/<marker_text>/start")
def start(marker_text: str) -> Response:
    """Restart the robot's evaluation window (robot, arena or admin key)."""
    marker = parse_marker(marker_text)
    require_robot(marker)
    return jsonify(window_json(marker, service().tracker.start(marker)))


@tracking.get("/<marker_text>/position")
def position(marker_text: str) -> Response:
    """The robot's latest position: x, y (m), heading (rad), time and age (s)."""
    marker = parse_marker(marker_text)
    _known(marker)
    try:
        return jsonify(position_json(service().tracker.position(marker)))
    except NoFixError as exc:
        raise ApiError(409, str(exc)) from exc


@tracking.get("/<marker_text>/fitness")
def fitness(marker_text: str) -> Response:
    """The window's fitness; with ?target_deg= also eq. 6.5 towards that direction.

    With target_ref=light the direction is taken from the bearing of the mating area's centre
    at the window's start, so target_deg=0 gives eq. 6.2's distProjection towards the LEDs.
    """
    marker = parse_marker(marker_text)
    _known(marker)
    target_deg = query_number(request.args, "target_deg", -1e6, 1e6)
    reference = request.args.get("target_ref", "floor")
    if reference not in TARGET_REFERENCES:
        raise ApiError(400, f"target_ref: must be one of {', '.join(TARGET_REFERENCES)}")
    tracker = service().tracker
    target = None
    if target_deg is not None:
        target = math.radians(target_deg)
        window = tracker.window(marker)
        if reference == "heading":
            target = None if window.heading is None else target + window.heading
        elif reference == "light":
            area = service().config.arena.mating_area
            target = (
                None
                if window.x is None or window.y is None
                else target + area.bearing_from(window.x, window.y)
            )
    report, directed = tracker.fitness(marker, target)
    start, end = tracker.poses(marker)
    body: dict[str, Any] = {
        "marker": marker,
        **fitness_json(report),
        DIRECTED_FIELD: None,
        POSES_FIELD: {
            "start": None if start is None else start.to_json(),
            "end": None if end is None else end.to_json(),
        },
    }
    if directed is not None and target_deg is not None:
        body[DIRECTED_FIELD] = {**directed_json(directed, target_deg), "target_ref": reference}
    return jsonify(body)


@tracking.get("/<marker_text>/trail")
def trail(marker_text: str) -> Response:
    """The robot's trail points since its window started, [t, x, y], at most 2000."""
    marker = parse_marker(marker_text)
    _known(marker)
    points = decimate(service().tracker.trail(marker), MAX_TRAIL_POINTS)
    return jsonify(marker=marker, points=[list(p) for p in points])


def _fix(item: object, index: int) -> Fix:
    where = f"fixes[{index}]"
    if not isinstance(item, dict):
        raise ApiError(400, f"{where}: must be an object")
    for name in ("marker", "x", "y", "heading", "t"):
        if name not in item:
            raise ApiError(400, f"{where}.{name}: required")
    heading = number(item["heading"], f"{where}.heading", -MAX_HEADING_RAD, MAX_HEADING_RAD)
    return Fix(
        marker=integer(item["marker"], f"{where}.marker", 0, MAX_MARKER),
        x=number(item["x"], f"{where}.x", -MAX_COORDINATE_M, MAX_COORDINATE_M),
        y=number(item["y"], f"{where}.y", -MAX_COORDINATE_M, MAX_COORDINATE_M),
        heading=math.remainder(heading, math.tau),
        t=number(item["t"], f"{where}.t", 0.0, MAX_TIME_S),
    )


@tracking.post("/fixes")
def push_fixes() -> Response:
    """A batch of fixes from a trusted source (tracker or admin key): {"fixes": [...]}."""
    require_tracker()
    body = json_object(request)
    items = body.get("fixes")
    if not isinstance(items, list):
        raise ApiError(400, "fixes: must be an array of fix objects")
    if len(items) > MAX_FIXES_PER_BATCH:
        raise ApiError(400, f"fixes: at most {MAX_FIXES_PER_BATCH} per batch")
    fixes = [_fix(item, i) for i, item in enumerate(items)]
    accepted, ignored = service().tracker.ingest(fixes)
    return jsonify(accepted=accepted, ignored=ignored)
