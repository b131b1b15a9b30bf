"""JSON shapes of the API's answers."""

from __future__ import annotations

import math
from typing import Any

from arena.floor_plan import MatingArea
from arena.server.config import ArenaGeometry
from arena.server.store import EvaluationRow
from arena.server.tracker import Evaluations, Position, RobotView
from arena.server.trails import DirectedFitness, FitnessReport, Window
from firmware.tracking import DISPLACEMENT_FIELD, DURATION_FIELD, PATH_FIELD


def decimate(
    points: list[tuple[float, float, float]], limit: int
) -> list[tuple[float, float, float]]:
    """At most about limit evenly spaced points, always keeping the newest."""
    step = max(1, math.ceil(len(points) / limit))
    chosen = points[::step]
    if points and chosen[-1] is not points[-1]:
        chosen.append(points[-1])
    return chosen


def position_json(position: Position) -> dict[str, Any]:
    """x, y (m), heading (rad), time (s) and age (s) of a fix."""
    s = position.sample
    return {
        "marker": position.marker,
        "x": s.x,
        "y": s.y,
        "heading": s.heading,
        "time": s.t,
        "age": position.age,
    }


def fitness_json(report: FitnessReport) -> dict[str, Any]:
    """The window's fitness values (m, s, m/s) and the online fitness."""
    online = report.online
    return {
        "start": report.start,
        DURATION_FIELD: report.duration,
        DISPLACEMENT_FIELD: report.displacement,
        PATH_FIELD: report.path,
        "speed": report.speed,
        "valid": report.valid,
        "reason": report.reason,
        "online": {
            "fitness": online.fitness,
            "path": online.path,
            "displacement": online.displacement,
            "window": online.window,
        },
    }


def directed_json(directed: DirectedFitness, target_deg: float) -> dict[str, Any]:
    """Eq. 6.5 with its parts (rad, m)."""
    return {
        "target_deg": target_deg,
        "target": math.remainder(directed.target, math.tau),
        "delta": directed.delta,
        "projection": directed.projection,
        "penalty": directed.penalty,
        "fitness": directed.fitness,
    }


def window_json(marker: int, window: Window) -> dict[str, Any]:
    """An evaluation window's start."""
    started_at = None if window.x is None else {"x": window.x, "y": window.y}
    return {"marker": marker, "start": window.t, "position": started_at}


def robot_json(view: RobotView) -> dict[str, Any]:
    """One robot on the dashboard: identity, life state, last fix and fitness."""
    return {
        "marker": view.marker,
        "name": view.name,
        "state": view.state,
        "state_time": view.state_t,
        "position": None if view.position is None else position_json(view.position),
        "fitness": fitness_json(view.report),
    }


def _closed_json(index: int, row: EvaluationRow) -> dict[str, Any]:
    return {
        "index": index,
        "start": row.window.t,
        "end": row.end_t,
        "duration": row.duration,
        "displacement": row.displacement,
        "path": row.path,
        "speed": row.speed,
        "online_fitness": row.online,
        "valid": row.valid,
        "reason": row.reason,
        "open": False,
    }


def _open_json(index: int, report: FitnessReport) -> dict[str, Any]:
    return {
        "index": index,
        "start": report.start,
        "end": None,
        "duration": report.duration,
        "displacement": report.displacement,
        "path": report.path,
        "speed": report.speed,
        "online_fitness": report.online.fitness,
        "valid": report.valid,
        "reason": report.reason,
        "open": True,
    }


def evaluations_json(marker: int, found: Evaluations) -> dict[str, Any]:
    """A robot's windows, oldest first, numbered 1.. over its life; the open one last."""
    shown = len(found.closed) + (found.open is not None)
    first = found.total - shown + 1
    windows = [_closed_json(first + i, row) for i, row in enumerate(found.closed)]
    if found.open is not None:
        windows.append(_open_json(found.total, found.open))
    return {"marker": marker, "total": found.total, "windows": windows}


def mating_area_json(area: MatingArea) -> dict[str, Any]:
    """The mating area's disc (m)."""
    return {"x": area.x, "y": area.y, "radius": area.radius}


def arena_json(arena: ArenaGeometry) -> dict[str, Any]:
    """The floor's size and the mating area (m), as arena.toml set them."""
    return {
        "size_x": arena.size_x,
        "size_y": arena.size_y,
        "mating_area": mating_area_json(arena.mating_area),
    }
