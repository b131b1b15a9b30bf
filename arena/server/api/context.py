"""The arena service behind the current request, and the key checks endpoints use."""

from __future__ import annotations

from flask import current_app, request

from arena.server.api.errors import ApiError
from arena.server.auth import KEY_HEADER, DeniedError
from arena.server.service import ArenaService
from arena.server.tracker import UnknownRobotError
from firmware.credentials import (
    NONCE_HEADER,
    ROBOT_HEADER,
    SIGNATURE_HEADER,
    TIME_HEADER,
)

SIGNED_HEADERS = (ROBOT_HEADER, TIME_HEADER, NONCE_HEADER, SIGNATURE_HEADER)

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


def request_signer() -> int | None:
    """The robot whose key signed this request (None: unsigned); ApiError 401/403 when the
    signature is malformed, unknown, wrong, stale or replayed."""
    svc = service()
    query = request.query_string.decode("latin-1")
    target = request.root_path + request.path + (f"?{query}" if query else "")
    try:
        return svc.verifier.signer(
            {h: v for h in SIGNED_HEADERS if (v := request.headers.get(h)) is not None},
            svc.tracker.public_key,
            request.method,
            target,
            request.get_data(cache=True),
            svc.wall(),
        )
    except DeniedError as exc:
        raise ApiError(exc.status, exc.message) from None


def require_robot(marker: int) -> None:
    """Allow a request signed by this robot's key, or the admin key; unsigned requests only in
    an open arena (robots_open). Unknown markers are 404."""
    svc = service()
    if not svc.tracker.known(marker):
        raise ApiError(404, str(UnknownRobotError(marker)))
    key = request_key()
    if svc.keys.is_admin(key):
        return
    if key is not None:
        raise _denied(key, f"act for robot {marker} (robots sign with their own keys)")
    signer = request_signer()
    if signer is None:
        if svc.robots_open and svc.tracker.public_key(marker) is None:
            return
        raise ApiError(
            401, f"{SIGNATURE_HEADER}: requests for robot {marker} must be signed by its key"
        )
    if signer != marker:
        raise ApiError(403, f"signed by robot {signer}: it may not act for robot {marker}")


def require_signed_robot() -> int:
    """The robot that signed this request (every mating offer must be signed)."""
    signer = request_signer()
    if signer is None:
        raise ApiError(401, f"{SIGNATURE_HEADER}: this request must be signed by a robot's key")
    return signer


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
