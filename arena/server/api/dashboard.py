"""/: the live dashboard (arena map, robots, trails, mating corner, fitness)."""

from __future__ import annotations

from flask import Blueprint, render_template

from arena.server.api.context import service

dashboard = Blueprint("dashboard", __name__)


@dashboard.get("/")
def index() -> str:
    """The dashboard page; its script polls /api/robots every 200 ms."""
    return render_template("dashboard.html", arena=service().config.arena)
