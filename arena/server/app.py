"""The Flask application factory of the arena server."""

from __future__ import annotations

from flask import Flask

from arena.mating.api import mating
from arena.server.api.context import EXTENSION
from arena.server.api.dashboard import dashboard
from arena.server.api.errors import register_error_handlers
from arena.server.api.robots import robots
from arena.server.api.tracking import tracking
from arena.server.config import ServerConfig
from arena.server.service import ArenaService

MAX_BODY_BYTES = 2 * 1024 * 1024


def create_app(config: ServerConfig, service: ArenaService | None = None) -> Flask:
    """The arena's WSGI app over service (a new ArenaService on config.data_dir if None)."""
    app = Flask(__name__)
    app.config["MAX_CONTENT_LENGTH"] = MAX_BODY_BYTES
    app.json.sort_keys = False  # type: ignore[attr-defined]
    app.extensions[EXTENSION] = service if service is not None else ArenaService(config)
    register_error_handlers(app)
    app.register_blueprint(tracking)
    app.register_blueprint(robots)
    app.register_blueprint(dashboard)
    app.register_blueprint(mating)
    return app


def service_of(app: Flask) -> ArenaService:
    """The ArenaService an app was created with."""
    found: ArenaService = app.extensions[EXTENSION]
    return found
