"""/api/robots: every robot with its life state, last fix and fitness; state reports."""

from __future__ import annotations

from flask import Blueprint, Response, jsonify, request

from arena.server.api.context import require_admin, require_robot, service
from arena.server.api.errors import ApiError
from arena.server.api.payloads import decimate, evaluations_json, robot_json
from arena.server.api.validation import json_object, parse_marker, query_integer, text
from arena.server.tracker import LIFE_STATES, UnknownRobotError
from firmware.credentials.keys import PUBLIC_KEY_RE

MAX_NAME = 64
TRAIL_POINTS_PER_ROBOT = 500
DEFAULT_EVALUATIONS = 1000
MAX_EVALUATIONS = 10_000

robots = Blueprint("robots", __name__, url_prefix="/api")


@robots.get("/robots")
def list_robots() -> Response:
    """Every robot seen or configured, by marker."""
    tracker = service().tracker
    return jsonify(time=tracker.now(), robots=[robot_json(v) for v in tracker.robots()])


@robots.get("/trails")
def trails() -> Response:
    """Every robot's trail since its window started, [[x, y], ...], at most 500 points each."""
    tracker = service().tracker
    result: dict[str, list[list[float]]] = {}
    for view in tracker.robots():
        points = decimate(tracker.trail(view.marker), TRAIL_POINTS_PER_ROBOT)
        result[str(view.marker)] = [[p[1], p[2]] for p in points]
    return jsonify(trails=result)


@robots.get("/robots/<marker_text>/evaluations")
def evaluations(marker_text: str) -> Response:
    """The robot's evaluation windows over its life with their fitness (?limit=, newest)."""
    marker = parse_marker(marker_text)
    limit = query_integer(request.args, "limit", 1, MAX_EVALUATIONS)
    try:
        found = service().tracker.evaluations(
            marker, DEFAULT_EVALUATIONS if limit is None else limit
        )
    except UnknownRobotError as exc:
        raise ApiError(404, str(exc)) from exc
    return jsonify(evaluations_json(marker, found))


@robots.post("/robots/<marker_text>/state")
def report_state(marker_text: str) -> Response:
    """A robot reports its life state: {"state": "learning" | ... | "cooldown"}."""
    marker = parse_marker(marker_text)
    require_robot(marker)
    body = json_object(request)
    state = body.get("state")
    if state not in LIFE_STATES:
        raise ApiError(400, f"state: must be one of {', '.join(LIFE_STATES)}")
    t = service().tracker.set_state(marker, str(state))
    return jsonify(marker=marker, state=state, time=t)


@robots.put("/robots/<marker_text>")
def register_robot(marker_text: str) -> Response:
    """Admin: make a robot known, with a name and/or its Ed25519 public key (64 hex digits):
    {"name": ..., "public_key": ...}. The robot's certificate is then at .../certificate."""
    marker = parse_marker(marker_text)
    require_admin()
    body = json_object(request)
    if "key" in body:
        raise ApiError(
            400, "key: robots have key pairs now: send the robot's public_key (docs/security.md)"
        )
    name = None if body.get("name") is None else text(body["name"], "name", MAX_NAME)
    public_key = body.get("public_key")
    if public_key is not None and (
        not isinstance(public_key, str) or PUBLIC_KEY_RE.fullmatch(public_key) is None
    ):
        raise ApiError(400, "public_key: must be 64 lower-case hex digits (an Ed25519 key)")
    service().tracker.register(marker, name, public_key)
    return jsonify(marker=marker, name=name, public_key_set=public_key is not None)


@robots.delete("/robots/<marker_text>/public_key")
def revoke_robot(marker_text: str) -> Response:
    """Admin: revoke the robot's key: its requests are refused from now on and no new
    certificate is issued (peers accept its last one until it expires: docs/security.md)."""
    marker = parse_marker(marker_text)
    require_admin()
    try:
        revoked = service().tracker.revoke(marker)
    except UnknownRobotError as exc:
        raise ApiError(404, str(exc)) from exc
    return jsonify(marker=marker, revoked=revoked)


@robots.get("/robots/<marker_text>/certificate")
def certificate(marker_text: str) -> Response:
    """The arena's certificate of the robot's registered key (public: it holds no secret)."""
    marker = parse_marker(marker_text)
    svc = service()
    if not svc.tracker.known(marker):
        raise ApiError(404, str(UnknownRobotError(marker)))
    public_key = svc.tracker.public_key(marker)
    if public_key is None:
        raise ApiError(404, f"robot {marker} has no public key registered with this arena")
    return jsonify(svc.authority.certify(marker, public_key, svc.wall()).to_json())
