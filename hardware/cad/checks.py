"""Printability checks on a piece's mesh: watertight, positive volume, fits the bed, and the
thinnest wall, measured.

Wall thickness: from the centroid of every triangle a ray goes inward (against the face
normal); where it first leaves the material is the wall's other side, and the distance is
the thickness there (the "shape diameter" along the normal). That counts only when the exit
surface faces back at the ray within WALL_CONE (60 degrees): a real opposite wall, or a
wedge sharper than 60 degrees, which is thin indeed; a ray that grazes out through a side
face next to an ordinary edge (say 87 degrees) measures the edge, not a wall, and is dropped.
The minimum over all triangles is the thinnest wall. Ray-triangle tests are Moller-Trumbore,
vectorised with numpy (no ray-acceleration library needed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from hardware.cad.dims import MIN_WALL
from hardware.cad.solids import Solid

BED_MM = (200.0, 200.0, 200.0)
_EPS = 1e-4
_CHUNK = 256
WALL_CONE_COS = 0.5  # cos 60 degrees


def to_mesh(solid: Solid) -> trimesh.Trimesh:
    """A manifold3d solid as a trimesh mesh (vertices in mm)."""
    mesh = solid.to_mesh()
    vertices = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    faces = np.asarray(mesh.tri_verts, dtype=np.int64)
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


def ray_hits(
    mesh: trimesh.Trimesh, origins: NDArray[np.float64], directions: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Distance along each ray to the nearest triangle in front of it (inf if none), and
    that triangle's index (-1 if none)."""
    tri = np.asarray(mesh.triangles)
    v0 = tri[:, 0]
    e1 = tri[:, 1] - v0
    e2 = tri[:, 2] - v0
    out = np.full(len(origins), np.inf)
    which = np.full(len(origins), -1, dtype=np.int64)
    for start in range(0, len(origins), _CHUNK):
        o = origins[start : start + _CHUNK, None, :]
        d = directions[start : start + _CHUNK, None, :]
        p = np.cross(d, e2[None])
        det = np.einsum("rtk,tk->rt", p, e1)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = o - v0[None]
        u = np.einsum("rtk,rtk->rt", s, p) * inv
        q = np.cross(s, e1[None])
        v = np.einsum("rtk,rtk->rt", d, q) * inv
        t = np.einsum("tk,rtk->rt", e2, q) * inv
        hit = ok & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (t > _EPS)
        dist = np.where(hit, t, np.inf)
        nearest = dist.argmin(axis=1)
        out[start : start + _CHUNK] = dist[np.arange(len(nearest)), nearest]
        which[start : start + _CHUNK] = np.where(
            np.isfinite(out[start : start + _CHUNK]), nearest, -1
        )
    return out, which


def wall_thickness(mesh: trimesh.Trimesh) -> NDArray[np.float64]:
    """Material thickness behind every triangle along its inward normal (mm); inf where the
    ray grazes out near an edge instead of meeting an opposite wall."""
    normals = np.asarray(mesh.face_normals)
    origins = np.asarray(mesh.triangles_center) - normals * _EPS
    dist, which = ray_hits(mesh, origins, -normals)
    facing = np.zeros(len(dist), dtype=bool)
    found = which >= 0
    facing[found] = np.einsum("ij,ij->i", normals[which[found]], -normals[found]) >= WALL_CONE_COS
    return np.where(facing, dist + _EPS, np.inf)


@dataclass(frozen=True)
class PrintReport:
    """What the checks found for one piece."""

    name: str
    watertight: bool
    volume_mm3: float
    extents_mm: tuple[float, float, float]
    min_wall_mm: float

    def problems(self, bed: tuple[float, float, float] = BED_MM) -> list[str]:
        """Readable reasons the piece would not print, empty when it is fine."""
        out = []
        if not self.watertight:
            out.append(f"{self.name}: mesh is not watertight")
        if self.volume_mm3 <= 0:
            out.append(f"{self.name}: volume {self.volume_mm3:.1f} mm3 is not positive")
        if any(e > b for e, b in zip(sorted(self.extents_mm), sorted(bed), strict=True)):
            out.append(f"{self.name}: {self.extents_mm} mm does not fit a {bed} mm bed")
        if self.min_wall_mm < MIN_WALL - 1e-6:
            out.append(f"{self.name}: thinnest wall {self.min_wall_mm:.2f} mm < {MIN_WALL} mm")
        return out


def check_piece(name: str, mesh: trimesh.Trimesh) -> PrintReport:
    """Run every check on one mesh."""
    extents = tuple(float(e) for e in mesh.extents)
    walls = wall_thickness(mesh)
    finite = walls[np.isfinite(walls)]
    return PrintReport(
        name,
        bool(mesh.is_watertight),
        float(mesh.volume),
        (extents[0], extents[1], extents[2]),
        float(finite.min()) if len(finite) else float("inf"),
    )
