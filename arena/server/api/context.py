"""The arena service behind the current request, and the key checks endpoints use."""

from __future__ import annotations

from flask import current_app, request

from arena.server.api.errors import ApiError
from arena.server.auth import KEY_HEADER
from arena.server.service import ArenaService
from arena.server.tracker import UnknownRobotError

EXTENSION = "arena"


def service() -> ArenaService:
    """The ArenaService of the running app."""
    found: ArenaService = current_app.extensions[EXTENSION]
    return found


def request_key() -> str | None:
    """The key the client sent, if any."""
    return request.headers.get(KEY_HEADER)


def _denied(key: str | None, what: str) -> ApiError:
    if key is None:
        return ApiError(401, f"{KEY_HEADER} header required: {what}")
    return ApiError(403, f"{KEY_HEADER}: this key may not {what}")


def require_robot(marker: int) -> None:
    """Allow the robot's own key, the arena key or the admin key; unknown markers are 404."""
    svc = service()
    if not svc.tracker.known(marker):
        raise ApiError(404, str(UnknownRobotError(marker)))
    key = request_key()
    if not svc.keys.may_act_for(key, svc.tracker.key_hash(marker)):
        raise _denied(key, f"act for marker {marker}")


def require_tracker() -> None:
    """Allow the tracker key or the admin key."""
    key = request_key()
    if not service().keys.may_push_fixes(key):
        raise _denied(key, "push fixes (tracker or admin key)")


def require_admin() -> None:
    """Allow only the admin key."""
    key = request_key()
    if not service().keys.is_admin(key):
        raise _denied(key, "do this (admin key)")
