"""Printed parts: manifold, inside their catalogue boxes, printable, connectors that fit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from genome.parts import PartType, part_size
from hardware.cad import part_geometry
from hardware.cad.checks import BED_MM, check_piece, to_mesh, wall_thickness
from hardware.cad.connector import common_screws, turned
from hardware.cad.dims import MIN_WALL, MM_PER_M, axis_offset_mm, thinnest_design_walls
from hardware.cad.hinges import CRADLE_HALF_Z

BAR_PARAMS = [
    (0.02, 0.0, 0.0),
    (0.10, math.pi / 2, 0.0),
    (0.05, -math.pi / 2, math.pi),
    (0.03, 0.5, 1.2),
    (0.042, math.radians(-3), math.radians(177)),
    (0.02, -1.2, 2.9),
]


def _all_geometries() -> list[tuple[str, object]]:
    out: list[tuple[str, object]] = [(t.value, part_geometry(t)) for t in PartType]
    out += [(f"bar{p}", part_geometry(PartType.PARAMETRIC_JOINT, p)) for p in BAR_PARAMS]
    out += [(f"core-{b}", part_geometry(PartType.CORE, (), b)) for b in ("pi3", "zero2")]
    return out


GEOMETRIES = _all_geometries()


@pytest.mark.parametrize(("label", "geometry"), GEOMETRIES, ids=[g[0] for g in GEOMETRIES])
def test_pieces_are_printable(label: str, geometry: object) -> None:
    from hardware.cad.model import PartGeometry

    assert isinstance(geometry, PartGeometry)
    for piece in geometry.pieces:
        report = check_piece(piece.name, to_mesh(piece.solid))
        assert report.problems(BED_MM) == [], label
        assert report.min_wall_mm >= MIN_WALL - 1e-6


@pytest.mark.parametrize("part_type", list(PartType))
def test_envelope_is_the_catalogue_box(part_type: PartType) -> None:
    geometry = part_geometry(part_type)
    lo_hi = np.array(geometry.union().bounding_box()).reshape(2, 3)
    half = np.array(part_size(part_type)) * MM_PER_M / 2
    assert np.allclose(lo_hi[0], -half, atol=1e-6)
    assert np.allclose(lo_hi[1], half, atol=1e-6)


@pytest.mark.parametrize("params", BAR_PARAMS)
def test_bars_stay_inside_their_box(params: tuple[float, float, float]) -> None:
    solid = part_geometry(PartType.PARAMETRIC_JOINT, params).pieces[0].solid
    lo_hi = np.array(solid.bounding_box()).reshape(2, 3)
    half = np.array(part_size(PartType.PARAMETRIC_JOINT, params)) * MM_PER_M / 2
    assert np.all(lo_hi[0] >= -half - 1e-6) and np.all(lo_hi[1] <= half + 1e-6)


def test_wall_measure_finds_a_thin_wall() -> None:
    import manifold3d

    thin = manifold3d.Manifold.cube((20, 20, 1.0))
    assert wall_thickness(to_mesh(thin)).min() == pytest.approx(1.0, abs=1e-3)
    assert check_piece("thin", to_mesh(thin)).problems() != []


def test_design_walls_are_thick_enough() -> None:
    walls = thinnest_design_walls()
    assert all(w >= MIN_WALL for w in walls.values()), walls


def test_connector_screws_fit_every_orientation() -> None:
    brick = part_geometry(PartType.FIXED_BRICK)
    hinge = part_geometry(PartType.ACTIVE_HINGE)
    for k in range(4):
        assert common_screws(hinge.parent_screws, k, brick.slot_screws[0]) == 4
    bar = part_geometry(PartType.PARAMETRIC_JOINT)
    assert common_screws(bar.parent_screws, 1, brick.slot_screws[0]) == 2
    assert common_screws(bar.parent_screws, 1, bar.slot_screws[0]) == 0
    assert turned(frozenset({0}), 3) == frozenset({3})


def test_bracket_clears_the_cradle_over_the_swing() -> None:
    hinge = part_geometry(PartType.ACTIVE_HINGE)
    frame, bracket = (p.solid for p in hinge.pieces)
    assert (frame ^ bracket).volume() == pytest.approx(0.0, abs=1e-6)
    x = part_size(PartType.ACTIVE_HINGE)[0] * MM_PER_M
    axis_x = -x / 2 + axis_offset_mm(PartType.ACTIVE_HINGE)
    for degrees in (-45.0, -20.0, 20.0, 45.0):
        turned_bracket = (
            bracket.translate((-axis_x, 0, 0)).rotate((0, degrees, 0)).translate((axis_x, 0, 0))
        )
        assert (frame ^ turned_bracket).volume() < 1.0, degrees
    assert part_size(PartType.ACTIVE_HINGE)[2] * MM_PER_M / 2 > CRADLE_HALF_Z


def test_unknown_board_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="unknown Pi board 'pi9'"):
        part_geometry(PartType.CORE, (), "pi9")
