"""The build pack's machine-readable files: STLs, the assembled preview, bom.csv, robot.toml
and the marker image."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import cv2
import numpy as np
import trimesh
from numpy.typing import NDArray
from PIL import Image

from firmware.config import RobotConfig, dump_config, parse_config
from genome.colours import colour_rgb
from genome.formats import format_genome, parse_text
from genome.genome import Genome
from hardware.cad.checks import to_mesh
from hardware.cad.dims import MARKER_MARGIN, MARKER_SIDE, REFERENCE_MARKER_IDS
from hardware.cad.model import Piece
from production.bom import MARKER_DICTIONARY, BomLine, marker_file, stl_path
from production.plan import UNCOLOURED, Plan, world_transform

MARKER_DPI = 300
_MM_PER_INCH = 25.4
PREVIEW_FILE = "assembly.glb"
GENOME_FILE = "genome.json"


def _exported(thing: trimesh.Trimesh | trimesh.Scene, file_type: str) -> bytes:
    """A mesh or scene as the bytes of a binary file type (stl, glb)."""
    data = thing.export(file_type=file_type)
    if not isinstance(data, bytes):
        raise TypeError(f"trimesh gave {type(data).__name__} for {file_type}, not bytes")
    return data


def print_mesh(piece: Piece) -> trimesh.Trimesh:
    """A piece turned to its print orientation and set on the bed (min z = 0, centred)."""
    mesh = to_mesh(piece.solid)
    mesh.vertices = np.asarray(mesh.vertices) @ piece.print_rotation.T
    lo, hi = mesh.bounds
    mesh.vertices = np.asarray(mesh.vertices) - np.array(
        [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]]
    )
    return mesh


def write_stls(plan: Plan, out: Path) -> list[Path]:
    """One STL per printed item, in a folder per colour."""
    written = []
    for item in plan.items:
        path = out / stl_path(item)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(_exported(print_mesh(item.piece), "stl"))
        written.append(path)
    return written


def _rgba(colour: str) -> NDArray[np.uint8]:
    rgb = (200, 200, 200) if colour == UNCOLOURED else colour_rgb(colour)
    return np.array([*rgb, 255], dtype=np.uint8)


def assembled_meshes(plan: Plan) -> list[tuple[str, trimesh.Trimesh]]:
    """Every piece of every part posed at rest in the world (mm), named by part id."""
    out = []
    meshes: dict[int, trimesh.Trimesh] = {}
    for pose in plan.poses:
        part = plan.body.part(pose.part_id)
        m = world_transform(pose)
        for k, piece in enumerate(plan.geometry[pose.part_id].pieces):
            if id(piece) not in meshes:
                meshes[id(piece)] = to_mesh(piece.solid)
            base = meshes[id(piece)]
            colours = np.tile(_rgba(part.colour or UNCOLOURED), (len(base.faces), 1))
            mesh = trimesh.Trimesh(
                vertices=np.asarray(base.vertices) @ m[:, :3].T + m[:, 3],
                faces=base.faces,
                face_colors=colours,
                process=False,
            )
            out.append((f"{pose.part_id}.{k}.{piece.name}", mesh))
    return out


def write_preview(plan: Plan, out: Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The assembled robot as GLB (metres, as glTF wants); returns its bounding box (mm)."""
    scene = trimesh.Scene()
    lows, highs = [], []
    for name, mesh in assembled_meshes(plan):
        lows.append(mesh.bounds[0])
        highs.append(mesh.bounds[1])
        mesh.vertices = np.asarray(mesh.vertices) * 0.001
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    (out / PREVIEW_FILE).write_bytes(_exported(scene, "glb"))
    return np.min(lows, axis=0), np.max(highs, axis=0)


def bom_csv(lines: list[BomLine]) -> str:
    """bom.csv text: category, item, quantity, colour, file, part ids, note."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["category", "item", "quantity", "colour", "file", "part_ids", "note"])
    for line in lines:
        writer.writerow(
            [
                line.category,
                line.item,
                line.quantity,
                line.colour,
                line.file,
                " ".join(line.part_ids),
                line.note,
            ]
        )
    return buf.getvalue()


def genome_text(genome: Genome) -> str:
    """genome.json text: the canonical JSON genome, checked by reading it back."""
    text = format_genome(genome, "json")
    if parse_text(text, "json", GENOME_FILE).genome != genome:
        raise ValueError(f"{GENOME_FILE} does not read back equal to the genome")
    return text


def config_text(config: RobotConfig) -> str:
    """robot.toml text, checked by reading it back."""
    text = dump_config(config)
    if parse_config(text, "robot.toml") != config:
        raise ValueError("robot.toml does not read back equal to its config")
    return text


def _marker_dictionary() -> cv2.aruco.Dictionary:
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, MARKER_DICTIONARY))


def check_marker_id(marker_id: int) -> None:
    """Refuse an id the dictionary lacks or the arena keeps for its floor reference markers."""
    count = int(_marker_dictionary().bytesList.shape[0])
    if not 0 <= marker_id < count:
        raise ValueError(f"marker id {marker_id} is not in {MARKER_DICTIONARY} (0..{count - 1})")
    if marker_id in REFERENCE_MARKER_IDS:
        ids = f"{REFERENCE_MARKER_IDS[0]}-{REFERENCE_MARKER_IDS[-1]}"
        raise ValueError(
            f"marker id {marker_id} is reserved: ids {ids} are the arena floor's reference "
            "markers, which the tracker never takes for a robot (docs/arena-setup.md); "
            "give the robot another id"
        )


def marker_image(marker_id: int) -> NDArray[np.uint8]:
    """The marker at MARKER_DPI: the black square MARKER_SIDE mm inside a white margin."""
    check_marker_id(marker_id)
    dictionary = _marker_dictionary()
    side = round(MARKER_SIDE / _MM_PER_INCH * MARKER_DPI)
    margin = round(MARKER_MARGIN / _MM_PER_INCH * MARKER_DPI)
    marker = cv2.aruco.generateImageMarker(dictionary, marker_id, side)
    return np.asarray(
        cv2.copyMakeBorder(marker, margin, margin, margin, margin, cv2.BORDER_CONSTANT, value=255)
    )


def write_marker(marker_id: int, out: Path) -> Path:
    """The marker PNG, with its DPI set so it prints at MARKER_PAPER mm."""
    path = out / marker_file(marker_id)
    Image.fromarray(marker_image(marker_id)).save(path, dpi=(MARKER_DPI, MARKER_DPI))
    return path
