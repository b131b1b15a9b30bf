"""The arena's Flask application factory: the server's blueprints and the mating server's.

It stands above both packages (arena.server, arena.mating), so neither imports the other
upward: the server knows nothing of mating; the mating server builds on the server's store
and request checks.
"""

from __future__ import annotations

from pathlib import Path

from flask import Flask

from arena.mating.api import MATING_EXTENSION, mating
from arena.mating.service import MatingService
from arena.server.api.context import EXTENSION
from arena.server.api.dashboard import dashboard
from arena.server.api.errors import register_error_handlers
from arena.server.api.robots import robots
from arena.server.api.tracking import tracking
from arena.server.config import ServerConfig
from arena.server.service import ArenaService

MAX_BODY_BYTES = 2 * 1024 * 1024
DASHBOARD = Path(__file__).resolve().parent / "server"  # the dashboard's static/ and templates/


def create_app(config: ServerConfig, service: ArenaService | None = None) -> Flask:
    """The arena's WSGI app over service (a new ArenaService on config.data_dir if None), with
    a mating server on the same data folder that closes with the service."""
    app = Flask(
        __name__, static_folder=DASHBOARD / "static", template_folder=DASHBOARD / "templates"
    )
    app.config["MAX_CONTENT_LENGTH"] = MAX_BODY_BYTES
    app.json.sort_keys = False  # type: ignore[attr-defined]
    arena = service if service is not None else ArenaService(config)
    app.extensions[EXTENSION] = arena
    mating_server = MatingService(arena.config.data_dir, eligibility=arena.mating_eligibility)
    arena.close_with(mating_server)
    app.extensions[MATING_EXTENSION] = mating_server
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


def mating_of(app: Flask) -> MatingService | None:
    """The mating server of an app (None once it was taken off)."""
    found: MatingService | None = app.extensions[MATING_EXTENSION]
    return found
