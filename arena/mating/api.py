"""/api/mating/offers, /api/offspring[/<id>[/genome.json|/build.zip]], /api/reproduction."""

from __future__ import annotations

import json
import shutil
import tempfile
import threading
import zipfile
from pathlib import Path
from typing import Any

from flask import Blueprint, Response, current_app, jsonify, request, send_file

from arena.mating.service import MatingService, OfferRefusedError
from arena.mating.store import OfferRow, OffspringRow
from arena.server.api.context import require_admin, require_signed_robot, service
from arena.server.api.errors import ApiError
from arena.server.api.validation import json_object
from hardware.cad.dims import REFERENCE_MARKER_IDS

MARKER_IDS = range(50)  # DICT_4X4_50, the arena's default marker dictionary
PACKS_DIR = "build-packs"
MAX_SQLITE_INTEGER = 2**63 - 1

MATING_EXTENSION = "arena.mating"  # app.extensions' key of the app's MatingService (or None)

mating = Blueprint("mating", __name__, url_prefix="/api")
_pack_lock = threading.Lock()


def mating_service() -> MatingService:
    """The mating server of the running app."""
    found: MatingService | None = current_app.extensions.get(MATING_EXTENSION)
    if found is None:
        raise ApiError(409, "the mating server is not running on this arena")
    return found


def _summary(row: OffspringRow) -> dict[str, Any]:
    genome = json.loads(row.genome)
    return {
        "id": row.id,
        "name": row.name,
        "pair": row.pair,
        "parents": [row.parent_a, row.parent_b],
        "generation": row.generation,
        "seed": row.seed,
        "operations": list(row.operations),
        "created": row.created_t,
        "parts": _count_parts(genome.get("body")),
    }


def _count_parts(node: Any) -> int:
    if not isinstance(node, dict):
        return 0
    children = node.get("children", {})
    items = children.values() if isinstance(children, dict) else children
    return 1 + sum(_count_parts(c.get("part", c) if isinstance(c, dict) else c) for c in items)


def _parent(half: OfferRow) -> dict[str, Any]:
    return {
        "robot": half.robot,
        "name": half.name,
        "fitness": half.fitness,
        "genome": json.loads(half.genome),
        "heritage": None if half.heritage is None else json.loads(half.heritage),
    }


@mating.post("/mating/offers")
def post_offer() -> tuple[Response, int]:
    """A robot's half of an agreed pair, signed with its own key."""
    svc = mating_service()
    signer = require_signed_robot()
    data = json_object(request)
    try:
        answer = svc.offer(data, signer)
    except OfferRefusedError as exc:
        raise ApiError(exc.status, exc.message) from None
    return jsonify(answer.to_json()), answer.http_status


@mating.get("/offspring")
def list_offspring() -> Response:
    """Every child, oldest first, and the kill switch's state."""
    svc = mating_service()
    return jsonify(offspring=[_summary(r) for r in svc.offspring()], reproduction=svc.status())


def _child(child_id: int) -> tuple[OffspringRow, list[OfferRow]]:
    if child_id > MAX_SQLITE_INTEGER:  # SQLite would refuse to look it up (OverflowError)
        raise ApiError(404, f"offspring {child_id}: no such child")
    found = mating_service().child(child_id)
    if found is None:
        raise ApiError(404, f"offspring {child_id}: no such child")
    return found


@mating.get("/offspring/<int:child_id>")
def get_offspring(child_id: int) -> Response:
    """A child's genome (canonical JSON object, lineage inside) and its parents' offers."""
    row, halves = _child(child_id)
    genome = json.loads(row.genome)
    return jsonify(
        **_summary(row),
        genome=genome,
        lineage=genome.get("lineage"),
        parent_offers=[_parent(h) for h in halves],
    )


@mating.get("/offspring/<int:child_id>/genome.json")
def get_genome(child_id: int) -> Response:
    """The child's genome as stored, byte for byte: the file a robot's [mating] genome names."""
    row, _ = _child(child_id)
    return Response(row.genome, mimetype="application/json")


def _marker(child_id: int) -> int:
    raw = request.args.get("marker")
    if raw is not None:
        if not (raw.isascii() and raw.isdigit()) or len(raw) > 3 or int(raw) not in MARKER_IDS:
            raise ApiError(400, f"marker: must be an integer 0..{MARKER_IDS[-1]}")
        if int(raw) in REFERENCE_MARKER_IDS:
            raise ApiError(400, f"marker: {raw} is one of the floor's reference markers")
        return int(raw)
    used = {view.marker for view in service().tracker.robots()}
    free = [m for m in MARKER_IDS if m not in used and m not in REFERENCE_MARKER_IDS]
    if not free:
        raise ApiError(409, "marker: every marker id is in use; pass ?marker=N")
    return free[0]


@mating.get("/offspring/<int:child_id>/build.zip")
def get_build_pack(child_id: int) -> Response:
    """The child's build pack from production, zipped (built once per marker, then cached)."""
    row, _ = _child(child_id)
    marker = _marker(child_id)
    try:
        from production.pack import PackOptions, build_pack
    except ImportError:
        raise ApiError(409, "build pack not available yet (production is not installed)") from None
    from genome.formats.canonical_json import parse_json

    svc = mating_service()
    packs = svc.data_dir / PACKS_DIR
    target = packs / f"offspring-{child_id}-marker-{marker}.zip"
    with _pack_lock:
        if not target.exists():
            packs.mkdir(parents=True, exist_ok=True)
            genome = parse_json(row.genome, f"offspring {child_id}").genome
            with tempfile.TemporaryDirectory(dir=packs) as work:
                folder = Path(work) / row.name
                try:
                    build_pack(genome, folder, PackOptions(marker_id=marker, name=row.name))
                except (ValueError, OSError) as exc:
                    raise ApiError(409, f"offspring {child_id}: no build pack: {exc}") from None
                partial = Path(work) / "pack.zip"
                with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
                    for path in sorted(folder.rglob("*")):
                        if path.is_file():
                            archive.write(path, Path(row.name) / path.relative_to(folder))
                shutil.move(partial, target)
    return send_file(
        target.resolve(),  # Flask resolves relative paths against the app, not the cwd
        mimetype="application/zip",
        as_attachment=True,
        download_name=f"{row.name}-marker-{marker}.zip",
    )


@mating.get("/reproduction")
def reproduction_status() -> Response:
    """Whether children are made, and how many halves and pairs wait."""
    return jsonify(mating_service().status())


@mating.post("/reproduction/<action>")
def reproduction_switch(action: str) -> Response:
    """The central kill switch (admin key): stop or start reproduction."""
    require_admin()
    svc = mating_service()
    if action == "stop":
        svc.stop()
        return jsonify(svc.status())
    if action == "start":
        made = svc.start()
        return jsonify(**svc.status(), made=[m.offspring for m in made if m.offspring is not None])
    raise ApiError(404, f"/api/reproduction/{action}: use stop or start")
