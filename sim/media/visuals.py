"""Optional visual meshes of the printed parts, from hardware/cad (skipped when it is absent).

Each mesh is written once per part type, parameters and hinge half as a Wavefront OBJ in the
part's own frame (mm) into a cache directory the world owns; a hinge's parent-side piece
(servo frame, outer leaf) goes with the parent link and its child-side piece with the child.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from sim.body.layout import LinkBox


def cad_available() -> bool:
    """Whether hardware/cad (and manifold3d) can be imported here."""
    try:
        import hardware.cad  # noqa: F401
    except ImportError:
        return False
    return True


def _write_obj(solid: Any, path: Path) -> None:
    mesh = solid.to_mesh()
    vertices = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    faces = np.asarray(mesh.tri_verts, dtype=np.int64) + 1
    lines = [f"v {x:.4f} {y:.4f} {z:.4f}" for x, y, z in vertices]
    lines += [f"f {a} {b} {c}" for a, b, c in faces]
    tmp = path.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n", encoding="ascii")
    tmp.replace(path)


def mesh_file(box: LinkBox, cache: Path) -> Path | None:
    """The OBJ of a box's printed piece(s), or None when the CAD cannot make it."""
    params = "-".join(f"{p:.4f}" for p in box.params)
    path = cache / f"{box.part_type.name.lower()}_{box.half}_{params}.obj"
    if path.exists():
        return path
    try:
        from hardware.cad import part_geometry

        geometry = part_geometry(box.part_type, box.params)
        if box.half == "whole" or len(geometry.pieces) < 2:
            solid = geometry.union()
        else:
            solid = geometry.pieces[0 if box.half == "parent" else 1].solid
        cache.mkdir(parents=True, exist_ok=True)
        _write_obj(solid, path)
    except (ImportError, ValueError, OSError):
        return None
    return path
