"""API errors: every failure is JSON {"error": "..."}; input errors are 4xx, never 500."""

from __future__ import annotations

import logging

from flask import Flask, Response, jsonify
from werkzeug.exceptions import HTTPException

log = logging.getLogger(__name__)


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

    @app.errorhandler(Exception)
    def _bug(exc: Exception) -> tuple[Response, int]:
        log.exception("internal error while serving a request")
        return error_response(500, "internal server error (logged)")
