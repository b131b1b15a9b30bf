"""API errors: every failure is JSON {"error": "..."}; input errors are 4xx, never 500."""

from __future__ import annotations

import logging
import sqlite3

from flask import Flask, Response, jsonify
from werkzeug.exceptions import HTTPException

log = logging.getLogger(__name__)
STORE_RETRY_AFTER_S = 1


class ApiError(Exception):
    """A client error with its HTTP status; the message names the field or the robot."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


def error_response(status: int, message: str) -> tuple[Response, int]:
    """The JSON body and status of an error."""
    return jsonify(error=message), status


def register_error_handlers(app: Flask) -> None:
    """Turn ApiError and HTTP errors into JSON; unexpected exceptions into a logged 500."""

    @app.errorhandler(ApiError)
    def _api_error(exc: ApiError) -> tuple[Response, int]:
        return error_response(exc.status, exc.message)

    @app.errorhandler(HTTPException)
    def _http_error(exc: HTTPException) -> tuple[Response, int]:
        status = exc.code or 500
        return error_response(status, exc.description or exc.name)

    @app.errorhandler(sqlite3.OperationalError)
    def _store_busy(exc: sqlite3.OperationalError) -> tuple[Response, int]:
        # The store is locked or cannot write (another process, a full or slow disk): the
        # request was fine, so ask the robot to come back instead of answering 500.
        log.warning("the store could not keep up: %s", exc)
        response, status = error_response(503, f"the arena's store is busy ({exc}); retry")
        response.headers["Retry-After"] = str(STORE_RETRY_AFTER_S)
        return response, status

    @app.errorhandler(Exception)
    def _bug(exc: Exception) -> tuple[Response, int]:
        log.exception("internal error while serving a request")
        return error_response(500, "internal server error (logged)")
