"""/: the live dashboard (arena map, robots, trails, mating area, fitness, offspring);
/api/arena: the floor and the mating area it draws."""

from __future__ import annotations

from flask import Blueprint, Response, jsonify, render_template

from arena.server.api.context import service
from arena.server.api.payloads import arena_json

dashboard = Blueprint("dashboard", __name__)


@dashboard.get("/")
def index() -> str:
    """The dashboard page; its script reads /api/arena and polls the other routes."""
    return render_template("dashboard.html")


@dashboard.get("/api/arena")
def arena() -> Response:
    """The floor's size and the mating area (m), as arena.toml set them."""
    return jsonify(arena_json(service().config.arena))
